# actors tests: *_test.cc form one binary; *_concurrent_test.cc a second one
# labelled 'concurrent' (determinism over env and thread counts), which
# scripts/test also runs under ThreadSanitizer.
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
file(GLOB _concurrent CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_concurrent_test.cc)
if(_concurrent)
  list(REMOVE_ITEM _srcs ${_concurrent})
  budvln_test(actors_concurrent SRCS ${_concurrent} DEPS budvln::actors)
endif()
if(_srcs)
  budvln_test(actors SRCS ${_srcs} DEPS budvln::actors)
endif()
