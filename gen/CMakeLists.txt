# gen: the house generator and the benchmark presets (`budvln generate`,
# `budvln dataset stats`). A layer above env: only apps (with their tests
# and benchmarks) link it, so actors and the learner never carry it.
file(GLOB _gen_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
budvln_library(gen
  SRCS ${_gen_srcs}
  DEPS budvln::env budvln::core
  PRIVATE_THIRD_PARTY nlohmann_json::nlohmann_json budvln_dep_opencv embree TBB::tbb)
