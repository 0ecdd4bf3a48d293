file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(_srcs)
  budvln_test(actors SRCS ${_srcs} DEPS budvln::actors)
endif()
