budvln_library(learner
  DEPS budvln::env budvln::model budvln::transport)
