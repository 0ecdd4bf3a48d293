# One helper makes every budvln library, test and benchmark target the same way.
#
# Layering is enforced by include roots, not by convention: the headers of
# module M are reachable as "M/..." only through the directory
# ${CMAKE_BINARY_DIR}/include_roots/M, which holds a single link M -> the
# module's source folder. That root is a PUBLIC include directory of M's target
# and nothing else, so a module sees exactly the headers of the modules it links
# (transitively). The dependency lists below are the dependency direction of
# docs/design.md; `env` including "model/..." fails to compile, and so does `actors`
# including "learner/..." (tests/layering checks both).

set(BUDVLN_WARNINGS -Wall -Wextra -Werror -Wno-missing-field-initializers)
set(BUDVLN_ISA_FLAGS "")
if(BUDVLN_NATIVE)
  set(BUDVLN_ISA_FLAGS -march=native)
endif()

set(BUDVLN_SAN_FLAGS "")
if(BUDVLN_SANITIZE)
  set(BUDVLN_SAN_FLAGS -fsanitize=${BUDVLN_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
endif()

# Flags for code we own (never applied to third-party code or globally).
function(budvln_apply_flags target)
  target_compile_options(${target} PRIVATE ${BUDVLN_WARNINGS} ${BUDVLN_ISA_FLAGS} ${BUDVLN_SAN_FLAGS})
  if(BUDVLN_SANITIZE)
    target_link_options(${target} PRIVATE ${BUDVLN_SAN_FLAGS})
  endif()
endfunction()

# budvln_include_root(<module> <source-dir>): creates the include root.
function(budvln_include_root module srcdir)
  set(root ${CMAKE_BINARY_DIR}/include_roots/${module})
  file(MAKE_DIRECTORY ${root})
  if(NOT EXISTS ${root}/${module})
    file(CREATE_LINK ${srcdir} ${root}/${module} SYMBOLIC)
  endif()
  set(BUDVLN_ROOT_${module} ${root} PARENT_SCOPE)
endfunction()

# budvln_library(<module> SRCS ... [DEPS budvln::x ...] [PUBLIC_THIRD_PARTY ...]
#                [PRIVATE_THIRD_PARTY ...])
# DEPS are budvln modules of lower layers; third-party libraries are listed
# separately so a module's public interface states what it exposes.
function(budvln_library module)
  cmake_parse_arguments(A "" "" "SRCS;DEPS;PUBLIC_THIRD_PARTY;PRIVATE_THIRD_PARTY" ${ARGN})
  set(target budvln_${module})
  budvln_include_root(${module} ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT A_SRCS)  # a module whose code is all in headers
    add_library(${target} INTERFACE)
    add_library(budvln::${module} ALIAS ${target})
    target_include_directories(${target} INTERFACE ${BUDVLN_ROOT_${module}})
    target_link_libraries(${target} INTERFACE ${A_DEPS} ${A_PUBLIC_THIRD_PARTY})
    return()
  endif()
  add_library(${target} STATIC ${A_SRCS})
  add_library(budvln::${module} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${BUDVLN_ROOT_${module}})
  target_link_libraries(${target} PUBLIC ${A_DEPS} ${A_PUBLIC_THIRD_PARTY}
                        PRIVATE ${A_PRIVATE_THIRD_PARTY})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  budvln_apply_flags(${target})
endfunction()

# The module graph of docs/design.md, checked by tests/layering: for every module,
# the modules whose headers it may see (itself and the layers below it).
set(BUDVLN_MODULES core env gen model transport actors learner)
set(BUDVLN_SEES_core core)
set(BUDVLN_SEES_env core env)
set(BUDVLN_SEES_gen core env gen)
set(BUDVLN_SEES_model core model)
set(BUDVLN_SEES_transport core transport)
set(BUDVLN_SEES_actors core env model transport actors)
set(BUDVLN_SEES_learner core env model transport learner)

# budvln_test(<name> SRCS ... DEPS ... [TIMEOUT s])
# One GoogleTest binary per module; every TEST is its own CTest case, named
# <name>.<Suite>.<Test> and labelled <name>. The label is the only one:
# gtest_discover_tests (CMake 3.25) splits a list-valued LABELS property into
# separate arguments, so scripts select by regular expressions over the name
# instead: *_concurrent (also run under TSan), *_slow (not under ASan).
function(budvln_test name)
  cmake_parse_arguments(A "" "TIMEOUT" "SRCS;DEPS" ${ARGN})
  set(target budvln_test_${name})
  add_executable(${target} ${A_SRCS})
  target_link_libraries(${target} PRIVATE ${A_DEPS} budvln_testing GTest::gmock GTest::gtest_main)
  budvln_apply_flags(${target})
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 300)
  endif()
  gtest_discover_tests(${target}
    TEST_PREFIX "${name}."
    DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    PROPERTIES LABELS "${name}" TIMEOUT ${A_TIMEOUT})
endfunction()

# budvln_bench(<name> SRCS ... DEPS ...): a Google Benchmark binary.
function(budvln_bench name)
  cmake_parse_arguments(A "" "" "SRCS;DEPS" ${ARGN})
  set(target budvln_bench_${name})
  add_executable(${target} ${A_SRCS})
  target_link_libraries(${target} PRIVATE ${A_DEPS} benchmark::benchmark)
  budvln_apply_flags(${target})
endfunction()
