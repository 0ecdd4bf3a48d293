file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
if(_srcs)
  budvln_bench(actors SRCS ${_srcs} DEPS budvln::actors budvln::gen)
endif()
