# env tests: every *_test.cc is one binary (label env); *_concurrent_test.cc
# files form a second binary with the label 'concurrent' as well, so
# scripts/test runs them under ThreadSanitizer.
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
file(GLOB _concurrent CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_concurrent_test.cc)
if(_concurrent)
  list(REMOVE_ITEM _srcs ${_concurrent})
  budvln_test(env_concurrent SRCS ${_concurrent} DEPS budvln::env LABELS env concurrent)
endif()
if(_srcs)
  budvln_test(env SRCS ${_srcs} DEPS budvln::env)
endif()
add_subdirectory(gen)
add_subdirectory(render)
