budvln_test(apps
  SRCS cli_test.cc
  DEPS budvln::core)
add_dependencies(budvln_test_apps budvln)

# Whole training runs (tens of seconds each): not under the sanitizers.
budvln_test(apps_train
  SRCS train_test.cc
  DEPS budvln::core
  LABELS apps slow
  TIMEOUT 900)
add_dependencies(budvln_test_apps_train budvln)
