# Google Benchmark suites, one folder per module (bench/<module>/), picked up
# when present. Commands and current figures: docs/benchmarks.md.
foreach(dir core env gen model transport actors learner apps python ab)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
