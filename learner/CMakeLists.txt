# learner: objectives, routing, the training loop, evaluation book-keeping,
# checkpoints of a run. Never includes actors/ (build-enforced).
file(GLOB_RECURSE _learner_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
budvln_library(learner
  SRCS ${_learner_srcs}
  DEPS budvln::env budvln::model budvln::transport
  PRIVATE_THIRD_PARTY nlohmann_json::nlohmann_json budvln_dep_opencv TBB::tbb)
