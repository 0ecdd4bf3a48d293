budvln_library(model
  DEPS budvln::core)
