budvln_library(env
  DEPS budvln::core)
