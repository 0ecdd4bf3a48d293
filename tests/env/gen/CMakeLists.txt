file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
budvln_test(env_gen SRCS ${_srcs} DEPS budvln::env)
