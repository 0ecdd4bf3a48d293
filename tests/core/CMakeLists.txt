budvln_test(core
  SRCS config_test.cc rng_test.cc run_dir_test.cc error_test.cc records_test.cc
  DEPS budvln::core)
