# env: the world (scenes, navmesh, motion, oracle, metrics, dataset I/O,
# sensors). Sources are picked up from env/ and its subfolder render/, so
# parallel work on them needs no edits here. The house generator is its own
# module above env (gen/).
file(GLOB_RECURSE _env_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
budvln_library(env
  SRCS ${_env_srcs}
  DEPS budvln::core
  PRIVATE_THIRD_PARTY budvln_dep_recast TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
                      ZLIB::ZLIB budvln_dep_opencv embree PkgConfig::BUDVLN_OSMESA TBB::tbb)
