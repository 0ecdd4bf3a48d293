# The `budvln` command. Each subcommand lives in its own cmd_*.cc and registers
# itself in main.cc.
string(REPLACE ";" "\\n" _deps "${BUDVLN_DEPENDENCY_VERSIONS}")
configure_file(build_info.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/apps/build_info.h @ONLY)

add_library(budvln_apps STATIC
  cli.cc
  cmd_compare.cc
  cmd_config.cc
  cmd_dataset.cc
  cmd_dataset_stats.cc
  cmd_transport.cc
  cmd_generate.cc
  cmd_render.cc
  cmd_train.cc
  cmd_actor.cc
  cmd_security.cc
  signals.cc
  local_actors.cc
  cmd_version.cc
  curves.cc
  eval_report.cc
  schema.cc)
budvln_include_root(apps ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(budvln_apps PUBLIC ${BUDVLN_ROOT_apps} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(budvln_apps PUBLIC
  budvln::core budvln::env budvln::gen budvln::model budvln::transport budvln::actors
  budvln::learner CLI11::CLI11)
target_link_libraries(budvln_apps PRIVATE TBB::tbb nlohmann_json::nlohmann_json budvln_dep_opencv)
# curves.cc runs this tree's scripts/plot_run.py.
target_compile_definitions(budvln_apps PRIVATE BUDVLN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# PIC: the Python module (python/) links it into a shared library.
set_target_properties(budvln_apps PROPERTIES POSITION_INDEPENDENT_CODE ON)
budvln_apply_flags(budvln_apps)

add_executable(budvln main.cc)
target_link_libraries(budvln PRIVATE budvln_apps)
budvln_apply_flags(budvln)
# The binary sits at the top of the build tree: build/<preset>/budvln.
set_target_properties(budvln PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
