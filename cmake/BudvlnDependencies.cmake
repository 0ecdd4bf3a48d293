# Finds every third-party dependency. Each one comes from a Debian package; when
# one is missing, configuration stops with a message naming that package, and
# scripts/install-deps installs them all.

set(BUDVLN_DEPENDENCY_VERSIONS "" CACHE INTERNAL "name=version pairs for 'budvln version'")

function(_budvln_missing what package)
  message(FATAL_ERROR
    "budvln: ${what} not found. Install the Debian package '${package}' "
    "(scripts/install-deps installs every dependency).")
endfunction()

function(_budvln_record name version)
  set(BUDVLN_DEPENDENCY_VERSIONS "${BUDVLN_DEPENDENCY_VERSIONS};${name}=${version}"
      CACHE INTERNAL "")
endfunction()

# budvln_find_config(<Package> <debian-package> [extra find_package args])
macro(budvln_find_config pkg debian)
  find_package(${pkg} ${ARGN} QUIET)
  if(NOT ${pkg}_FOUND)
    _budvln_missing("${pkg} (CMake package)" "${debian}")
  endif()
  _budvln_record(${pkg} "${${pkg}_VERSION}")
endmacro()

# budvln_find_plain(<target> <debian-package> HEADER <h> [PATH_SUFFIX <dir>] LIBS <l...>)
# Makes an IMPORTED INTERFACE target for a library that ships no CMake config.
function(budvln_find_plain target debian)
  cmake_parse_arguments(A "" "HEADER;PATH_SUFFIX" "LIBS" ${ARGN})
  find_path(_inc_${target} ${A_HEADER} PATH_SUFFIXES ${A_PATH_SUFFIX})
  if(NOT _inc_${target})
    _budvln_missing("header ${A_HEADER}" "${debian}")
  endif()
  set(libs "")
  foreach(l IN LISTS A_LIBS)
    find_library(_lib_${target}_${l} ${l})
    if(NOT _lib_${target}_${l})
      _budvln_missing("library ${l}" "${debian}")
    endif()
    list(APPEND libs ${_lib_${target}_${l}})
  endforeach()
  add_library(${target} INTERFACE IMPORTED GLOBAL)
  target_include_directories(${target} SYSTEM INTERFACE ${_inc_${target}})
  target_link_libraries(${target} INTERFACE ${libs})
endfunction()

find_package(Threads REQUIRED)
find_package(PkgConfig QUIET)
if(NOT PKG_CONFIG_FOUND)
  _budvln_missing("pkg-config" "pkg-config")
endif()

budvln_find_config(Eigen3 libeigen3-dev 3.4 CONFIG)
budvln_find_config(yaml-cpp libyaml-cpp-dev)
budvln_find_config(CLI11 libcli11-dev)
budvln_find_config(spdlog libspdlog-dev)
budvln_find_config(nlohmann_json nlohmann-json3-dev)
budvln_find_config(TinyGLTF libtinygltf-dev)
budvln_find_config(TBB libtbb-dev)
budvln_find_config(embree libembree-dev 3)
budvln_find_config(fastcdr libfastcdr-dev)
budvln_find_config(fastrtps libfastrtps-dev)
find_package(ZLIB QUIET)
if(NOT ZLIB_FOUND)
  _budvln_missing("zlib" "zlib1g-dev")
endif()
_budvln_record(zlib "${ZLIB_VERSION_STRING}")

# OpenBLAS, the pthread flavour by its own paths (cblas.h of the generic
# libblas-dev is the reference BLAS's, and the serial flavour is not
# documented as safe to call from several threads at once).
find_path(_inc_budvln_dep_openblas openblas_config.h
  PATHS /usr/include/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-pthread NO_DEFAULT_PATH)
find_library(_lib_budvln_dep_openblas openblas
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-pthread NO_DEFAULT_PATH)
if(NOT _inc_budvln_dep_openblas OR NOT _lib_budvln_dep_openblas)
  _budvln_missing("OpenBLAS (pthread flavour)" "libopenblas-pthread-dev")
endif()
add_library(budvln_dep_openblas INTERFACE IMPORTED GLOBAL)
target_include_directories(budvln_dep_openblas SYSTEM INTERFACE ${_inc_budvln_dep_openblas})
target_link_libraries(budvln_dep_openblas INTERFACE ${_lib_budvln_dep_openblas})
file(STRINGS "${_inc_budvln_dep_openblas}/openblas_config.h" _ob_ver REGEX "OPENBLAS_VERSION ")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" _ob_ver "${_ob_ver}")
_budvln_record(openblas "${_ob_ver}")

budvln_find_plain(budvln_dep_recast librecast-dev
  HEADER Recast.h PATH_SUFFIX recastnavigation LIBS Recast Detour)
_budvln_record(recastnavigation "1.x")

budvln_find_plain(budvln_dep_opencv
  "libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev"
  HEADER opencv2/core.hpp PATH_SUFFIX opencv4
  LIBS opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
pkg_check_modules(BUDVLN_OPENCV_PC QUIET opencv4)
file(STRINGS "${_inc_budvln_dep_opencv}/opencv2/core/version.hpp" _cv_ver REGEX "#define CV_VERSION_(MAJOR|MINOR|REVISION) ")
string(REGEX REPLACE "[^0-9;]" "" _cv_ver "${_cv_ver}")
string(REPLACE ";" "." _cv_ver "${_cv_ver}")
_budvln_record(opencv "${_cv_ver}")
# OpenCV's DNN module: the frozen pretrained encoders (model/onnx_encoder.h).
budvln_find_plain(budvln_dep_opencv_dnn libopencv-dnn-dev
  HEADER opencv2/dnn.hpp PATH_SUFFIX opencv4 LIBS opencv_dnn)

pkg_check_modules(BUDVLN_OSMESA QUIET IMPORTED_TARGET osmesa)
if(NOT BUDVLN_OSMESA_FOUND)
  _budvln_missing("OSMesa (pkg-config osmesa)" "libosmesa6-dev")
endif()
_budvln_record(osmesa "${BUDVLN_OSMESA_VERSION}")

find_program(BUDVLN_FASTDDSGEN fastddsgen)
if(NOT BUDVLN_FASTDDSGEN)
  _budvln_missing("fastddsgen (IDL code generator)" "fastddsgen")
endif()

if(BUDVLN_BUILD_TESTS)
  budvln_find_config(GTest "libgtest-dev libgmock-dev")
endif()
if(BUDVLN_BUILD_BENCH)
  budvln_find_config(benchmark libbenchmark-dev)
endif()
