# Use ccache for every compile when it is installed (Debian package: ccache).
find_program(BUDVLN_CCACHE ccache)
if(BUDVLN_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${BUDVLN_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${BUDVLN_CCACHE})
endif()
