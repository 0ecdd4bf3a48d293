budvln_library(core
  SRCS config.cc error.cc log.cc rng.cc run_dir.cc run_id.cc
  PUBLIC_THIRD_PARTY spdlog::spdlog Threads::Threads
  PRIVATE_THIRD_PARTY yaml-cpp)
