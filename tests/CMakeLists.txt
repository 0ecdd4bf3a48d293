# Per-module test suites: tests/<module>/CMakeLists.txt, picked up when present.
add_subdirectory(testing)
add_subdirectory(layering)
foreach(dir core env model transport actors learner apps integration)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
