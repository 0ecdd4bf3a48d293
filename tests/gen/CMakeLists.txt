# Generator tests: *_test.cc form gen; *_concurrent_test.cc (1 vs 2
# threads) form gen_concurrent with the 'concurrent' label as well;
# *_cli_test.cc run the budvln command (gen_cli, built after budvln).
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
file(GLOB _concurrent CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_concurrent_test.cc)
file(GLOB _cli CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_cli_test.cc)
list(REMOVE_ITEM _srcs ${_concurrent} ${_cli})
budvln_test(gen SRCS ${_srcs} gen_testing.cc DEPS budvln::gen)
budvln_test(gen_concurrent SRCS ${_concurrent} gen_testing.cc DEPS budvln::gen)
if(_cli AND TARGET budvln)
  budvln_test(gen_cli SRCS ${_cli} DEPS budvln::gen)
  add_dependencies(budvln_test_gen_cli budvln)
endif()
