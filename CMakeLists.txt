# budvln: a C++ actor-learner trainer for vision-language navigation.
# Layout and dependency direction: docs/design.md.
cmake_minimum_required(VERSION 3.25)
project(budvln VERSION 0.1.0 LANGUAGES CXX C)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Release, Debug, RelWithDebInfo" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BUDVLN_NATIVE "Compile project code for the build host's ISA (-march=native)" ON)
set(BUDVLN_SANITIZE "" CACHE STRING "Sanitizers for project code and tests: '', 'address,undefined' or 'thread'")
option(BUDVLN_BUILD_TESTS "Build the test suites" ON)
option(BUDVLN_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(BUDVLN_FUZZ "Build the libFuzzer targets (clang; the fuzz preset)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(BudvlnCcache)
include(BudvlnDependencies)
include(BudvlnHelpers)

if(BUDVLN_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# Modules, lowest layer first (see BudvlnHelpers.cmake for how the layering is
# enforced: a module sees only the include roots of the modules it links).
add_subdirectory(core)
add_subdirectory(env)
add_subdirectory(gen)
add_subdirectory(model)
add_subdirectory(transport)
add_subdirectory(actors)
add_subdirectory(learner)
add_subdirectory(apps)
add_subdirectory(python)

if(BUDVLN_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(BUDVLN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(BUDVLN_FUZZ)
  add_subdirectory(fuzz)
endif()
