# Transport tests. `transport`: the wire codec (single-threaded). The rest are
# concurrent (Fast DDS threads, several processes) and carry the 'concurrent'
# label, so scripts/test also runs them under ThreadSanitizer.
add_library(budvln_transport_testkit STATIC sample_records.cc shm_guard.cc)
target_include_directories(budvln_transport_testkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(budvln_transport_testkit PUBLIC budvln::core)
budvln_apply_flags(budvln_transport_testkit)

budvln_test(transport
  SRCS codec_test.cc
  DEPS budvln::transport budvln_transport_testkit
  TIMEOUT 60)

budvln_test(transport_concurrent
  SRCS conformance_test.cc
  DEPS budvln::transport budvln_transport_testkit
  LABELS concurrent
  TIMEOUT 120)
