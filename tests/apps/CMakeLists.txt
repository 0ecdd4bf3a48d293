budvln_test(apps
  SRCS cli_test.cc curves_test.cc
  DEPS budvln::core budvln_apps budvln_dep_opencv)
add_dependencies(budvln_test_apps budvln)

# Whole training runs (tens of seconds each): *_slow, so not under ASan.
budvln_test(apps_slow
  SRCS train_test.cc distributed_test.cc
  DEPS budvln::core budvln::env budvln_transport_testkit
  TIMEOUT 900)
add_dependencies(budvln_test_apps_slow budvln budvln_transport_peer)
# A bad peer for the distributed tests: publishes rollouts of unknown tasks.
target_compile_definitions(budvln_test_apps_slow PRIVATE
  BUDVLN_TRANSPORT_PEER="$<TARGET_FILE:budvln_transport_peer>")
