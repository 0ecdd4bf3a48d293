# The model's tests. *_concurrent_test.cc form a second binary labelled
# "concurrent" (thread-count determinism), which scripts/test also runs
# under TSan.
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
file(GLOB _concurrent CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_concurrent_test.cc)
if(_concurrent)
  list(REMOVE_ITEM _srcs ${_concurrent})
  budvln_test(model_concurrent SRCS ${_concurrent} DEPS budvln::model)
endif()
if(_srcs)
  budvln_test(model SRCS ${_srcs} DEPS budvln::model)
endif()
