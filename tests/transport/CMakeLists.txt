# Transport tests. `transport`: the wire codec and the chunk reassembler
# (single-threaded). The rest are concurrent (Fast DDS threads, several
# processes, the budvln binary) and are named *_concurrent, which makes
# scripts/test build them and run them under ThreadSanitizer too.
add_library(budvln_transport_testkit STATIC sample_records.cc fresh_domain.cc shm_guard.cc)
target_include_directories(budvln_transport_testkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(budvln_transport_testkit PUBLIC budvln::core budvln::transport budvln_testing)
budvln_apply_flags(budvln_transport_testkit)

budvln_test(transport
  SRCS codec_test.cc reassembler_test.cc shm_reaper_test.cc
  DEPS budvln::transport budvln_transport_testkit
  TIMEOUT 60)

budvln_test(transport_concurrent
  SRCS conformance_test.cc flow_control_test.cc profiles_test.cc security_test.cc
  DEPS budvln::transport budvln_transport_testkit
  TIMEOUT 120)

add_executable(budvln_transport_peer peer_main.cc)
target_link_libraries(budvln_transport_peer PRIVATE budvln::transport budvln_transport_testkit)
budvln_apply_flags(budvln_transport_peer)

budvln_test(transport_multiprocess_concurrent
  SRCS multiprocess_test.cc
  DEPS budvln::transport budvln_transport_testkit
  TIMEOUT 120)
target_compile_definitions(budvln_test_transport_multiprocess_concurrent PRIVATE
  BUDVLN_TRANSPORT_PEER="$<TARGET_FILE:budvln_transport_peer>")
add_dependencies(budvln_test_transport_multiprocess_concurrent budvln_transport_peer)

# Runs the `budvln` binary (transport probe).
budvln_test(transport_probe_concurrent
  SRCS probe_test.cc
  DEPS budvln::transport budvln_transport_testkit
  TIMEOUT 60)
add_dependencies(budvln_test_transport_probe_concurrent budvln)
