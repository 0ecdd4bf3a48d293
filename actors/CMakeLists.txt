budvln_library(actors
  DEPS budvln::env budvln::model budvln::transport)
