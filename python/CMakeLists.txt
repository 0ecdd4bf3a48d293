# python: `import budvln` (pybind11), budvln's environments (VecEnv) and
# dataset tools for Python and PyTorch users. The module lands in
# <build>/python/ (PYTHONPATH=build/release/python); its C++ core
# (budvln_python_core) is what the C++ tests and benchmarks use.
# Debian's python (its numpy, torch and pytest come from Debian packages),
# whatever python comes first on PATH.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The python the module is built for")
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE FILEPATH "pybind11's name for it")
find_package(Python3 COMPONENTS Interpreter Development REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

add_library(budvln_python_core STATIC vec_env.cc tools.cc)
budvln_include_root(python ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(budvln_python_core PUBLIC ${BUDVLN_ROOT_python})
target_link_libraries(budvln_python_core PUBLIC budvln::env PRIVATE TBB::tbb)
set_target_properties(budvln_python_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
budvln_apply_flags(budvln_python_core)

pybind11_add_module(budvln_python module.cc)
set_target_properties(budvln_python PROPERTIES OUTPUT_NAME budvln
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(budvln_python PRIVATE budvln_python_core budvln_apps budvln::gen budvln::model)
budvln_apply_flags(budvln_python)
