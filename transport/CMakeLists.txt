budvln_library(transport
  DEPS budvln::core)
