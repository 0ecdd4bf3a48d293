# actors: episode protocols (probe, group, rollback, DAgger, demos, eval),
# batched inference over env copies, the actor loop. Never includes learner/.
file(GLOB_RECURSE _actors_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
budvln_library(actors
  SRCS ${_actors_srcs}
  DEPS budvln::env budvln::model budvln::transport
  PRIVATE_THIRD_PARTY TBB::tbb)
