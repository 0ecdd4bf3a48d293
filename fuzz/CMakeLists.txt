# libFuzzer targets (clang only): every deserializer of outside input. Built by
# the `fuzz` preset and run for a bounded number of inputs by scripts/fuzz.
# Each target links the module it fuzzes, instrumented with
# -fsanitize=fuzzer-no-link (plus the preset's ASan/UBSan), and itself with
# -fsanitize=fuzzer (libFuzzer's main).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "BUDVLN_FUZZ needs clang (libFuzzer): use the fuzz preset")
endif()

function(budvln_fuzz name)
  cmake_parse_arguments(A "" "" "DEPS" ${ARGN})
  set(target budvln_fuzz_${name})
  add_executable(${target} ${name}_fuzz.cc)
  target_link_libraries(${target} PRIVATE ${A_DEPS})
  budvln_apply_flags(${target})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  list(APPEND BUDVLN_FUZZ_TARGETS ${target})
  set(BUDVLN_FUZZ_TARGETS ${BUDVLN_FUZZ_TARGETS} PARENT_SCOPE)
endfunction()

budvln_fuzz(records DEPS budvln::transport)
# Only for the header-only constants of sample_records.h (the seeds' run id)
# and the headers it includes.
target_include_directories(budvln_fuzz_records PRIVATE ${CMAKE_SOURCE_DIR}/tests/transport
                                                       ${CMAKE_SOURCE_DIR}/tests/testing)
budvln_fuzz(config DEPS budvln_apps)
budvln_fuzz(dataset DEPS budvln::env)
budvln_fuzz(scene DEPS budvln::env)
budvln_fuzz(navmesh DEPS budvln::env)
budvln_fuzz(checkpoint DEPS budvln::model)
target_include_directories(budvln_fuzz_checkpoint PRIVATE ${CMAKE_SOURCE_DIR}/tests/model)
budvln_fuzz(run_state DEPS budvln::learner)
add_custom_target(budvln_fuzz DEPENDS ${BUDVLN_FUZZ_TARGETS})

# Seed corpora: valid inputs the fuzzers mutate (scripts/fuzz writes them).
add_executable(budvln_fuzz_seeds seeds_main.cc ${CMAKE_SOURCE_DIR}/tests/transport/sample_records.cc)
target_include_directories(budvln_fuzz_seeds PRIVATE ${CMAKE_SOURCE_DIR}/tests/transport
                                                     ${CMAKE_SOURCE_DIR}/tests/testing
                                                     ${CMAKE_SOURCE_DIR}/tests/model)
target_link_libraries(budvln_fuzz_seeds PRIVATE budvln::transport budvln::env budvln::model
                                                budvln::learner)
budvln_apply_flags(budvln_fuzz_seeds)
add_dependencies(budvln_fuzz budvln_fuzz_seeds)
