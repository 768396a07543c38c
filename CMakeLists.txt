# coop_common.native_ext: Pinocchio (pin wheel headers) on casadi::SX and double, for Python.
# Built by scikit-build-core inside `pip install -e .`; dependencies come from the build
# environment's pin, casadi and cmeel-eigen wheels (csrc/find_deps.py locates them).
cmake_minimum_required(VERSION 3.18)
project(aslb_coop_native LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

execute_process(
  COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/csrc/find_deps.py"
  OUTPUT_VARIABLE _deps ERROR_VARIABLE _deps_err RESULT_VARIABLE _deps_rc)
if(NOT _deps_rc EQUAL 0)
  message(FATAL_ERROR "${_deps_err}")
endif()
string(REGEX MATCH "PREFIX=([^\n]*)" _m "${_deps}")
set(PIN_PREFIX "${CMAKE_MATCH_1}")
string(REGEX MATCH "CASADI_DIR=([^\n]*)" _m "${_deps}")
set(CASADI_DIR "${CMAKE_MATCH_1}")
string(REGEX MATCH "CASADI_LIB=([^\n]*)" _m "${_deps}")
set(CASADI_LIB "${CMAKE_MATCH_1}")
string(REGEX MATCH "EIGEN_INCLUDE=([^\n]*)" _m "${_deps}")
set(EIGEN_INCLUDE "${CMAKE_MATCH_1}")
message(STATUS "aslb native: Pinocchio ${PIN_PREFIX}, casadi ${CASADI_DIR}, Eigen ${EIGEN_INCLUDE}")

# Pinocchio header-only (no PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION): only Boost.Serialization
# is linked, for the model archives handed over from Python.
add_library(aslb_deps INTERFACE)
target_include_directories(aslb_deps SYSTEM INTERFACE
  "${PIN_PREFIX}/include" "${CASADI_DIR}/include" "${EIGEN_INCLUDE}")
target_compile_definitions(aslb_deps INTERFACE
  BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS BOOST_MPL_LIMIT_LIST_SIZE=30
  BOOST_MPL_LIMIT_VECTOR_SIZE=30 BOOST_FUSION_INVOKE_MAX_ARITY=12)
target_link_libraries(aslb_deps INTERFACE
  "${PIN_PREFIX}/lib/libboost_serialization.so" "${CASADI_LIB}")

# One translation unit per SX algorithm (they parallelise; -O1: the SX graph is built once).
set(SX_SOURCES csrc/sx_aba.cpp csrc/sx_crba.cpp csrc/sx_rnea.cpp csrc/sx_coriolis.cpp
               csrc/sx_frames.cpp)
set_source_files_properties(${SX_SOURCES} PROPERTIES COMPILE_OPTIONS "-O1")

# The double-precision solvers: -O3.
set(NUMERIC_SOURCES csrc/distributed.cpp csrc/eom_native.cpp)
set_source_files_properties(${NUMERIC_SOURCES} PROPERTIES COMPILE_OPTIONS "-O3")

find_package(Threads REQUIRED)
pybind11_add_module(native_ext MODULE csrc/module.cpp csrc/archive.cpp csrc/sx_common.cpp
                    ${SX_SOURCES} ${NUMERIC_SOURCES})
target_link_libraries(native_ext PRIVATE Threads::Threads)
target_link_libraries(native_ext PRIVATE aslb_deps)
target_compile_options(native_ext PRIVATE -Wall -Wno-unused-local-typedefs)
# The libraries live in the runtime's site-packages beside the package; coop_common.native also
# imports pinocchio and casadi first, which loads them by soname.
set_target_properties(native_ext PROPERTIES
  INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../casadi"
  BUILD_WITH_INSTALL_RPATH ON)
install(TARGETS native_ext LIBRARY DESTINATION coop_common)
