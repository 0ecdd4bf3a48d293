file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(_srcs)
  budvln_test(learner SRCS ${_srcs} DEPS budvln::learner budvln_dep_opencv)
endif()
