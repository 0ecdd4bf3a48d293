budvln_test(apps
  SRCS cli_test.cc
  DEPS budvln::core)
add_dependencies(budvln_test_apps budvln)
