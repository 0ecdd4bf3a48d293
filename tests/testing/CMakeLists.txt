add_library(budvln_testing STATIC testing.cc)
target_include_directories(budvln_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
budvln_apply_flags(budvln_testing)
target_compile_definitions(budvln_testing PRIVATE
  BUDVLN_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BUDVLN_TEST_BINARY_DIR="${CMAKE_BINARY_DIR}")
