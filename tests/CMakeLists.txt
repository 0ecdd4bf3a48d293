# Per-module test suites, one folder each (tests/<module>/CMakeLists.txt).
add_subdirectory(testing)
add_subdirectory(layering)
foreach(dir core env gen model transport actors learner apps python slurm)
  add_subdirectory(${dir})
endforeach()
