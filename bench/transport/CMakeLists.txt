# Transport benchmarks (docs/benchmarks.md, section "transport"). The sample
# records come from the test kit of tests/transport.
add_library(budvln_transport_benchkit STATIC
  ${CMAKE_SOURCE_DIR}/tests/transport/sample_records.cc)
target_include_directories(budvln_transport_benchkit PUBLIC ${CMAKE_SOURCE_DIR}/tests/transport
                                                         ${CMAKE_SOURCE_DIR}/tests/testing)
target_link_libraries(budvln_transport_benchkit PUBLIC budvln::core)
budvln_apply_flags(budvln_transport_benchkit)

budvln_bench(transport
  SRCS transport_bench.cc
  DEPS budvln::transport budvln_transport_benchkit)
