cmake_minimum_required(VERSION 3.22)
project(vbic VERSION 0.1.0 DESCRIPTION "Vision-based impedance control" LANGUAGES CXX)

# The tests, benchmarks and tools are vbic's own: on by default only when vbic is the top-level
# project, off when a parent project adds it with add_subdirectory or FetchContent.
option(VBIC_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(VBIC_BUILD_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(VBIC_BUILD_TOOLS "Build the developer tools (tools/: accuracy sweeps, data generators)" ${PROJECT_IS_TOP_LEVEL})
option(VBIC_BUILD_APPS "Build the vbic command-line tool" ON)
option(VBIC_FUZZ_TESTS "Register the (minutes-long) parser fuzzing under ctest, label fuzz" OFF)
option(VBIC_WERROR "Treat warnings in vbic's own code as errors" OFF)
option(BUILD_SHARED_LIBS "Build the vbic modules as shared libraries" ON)
# Static modules are not offered: their private dependencies (OpenCV, Ceres and its glog and
# BLAS, yaml-cpp, assimp, ODE, OSMesa and EGL through pkg-config) would all have to be found again
# by every consumer of the exported package, and Debian ships several of them without static
# archives, so no static build of vbic links there (docs/architecture.md).
if(NOT BUILD_SHARED_LIBS)
  message(FATAL_ERROR "vbic: BUILD_SHARED_LIBS=OFF is not supported; the modules are built shared "
                      "(their private dependencies OpenCV, Ceres, yaml-cpp, assimp, ODE, OSMesa and EGL stay "
                      "inside them). Configure with -DBUILD_SHARED_LIBS=ON.")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(VbicModule)
include(VbicSanitize)

# vbic/version.hpp from the project's VERSION, into the build's include folder (installed below).
set(VBIC_GENERATED_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
configure_file(cmake/version.hpp.in ${VBIC_GENERATED_INCLUDE_DIR}/vbic/version.hpp @ONLY)

# Installed executables and libraries find their siblings relative to themselves.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# The Python module (python/, pybind11): on by default when pybind11 is found and vbic is the
# top-level project. Debian's interpreter carries python3-numpy; another python3 first in PATH
# (pyenv, a virtualenv) may not, so it is the default one (-DPython_EXECUTABLE=... to change).
if(PROJECT_IS_TOP_LEVEL OR VBIC_BUILD_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the vbic module is built for")
  endif()
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
endif()
set(vbic_python_default OFF)
if(PROJECT_IS_TOP_LEVEL AND pybind11_FOUND)
  set(vbic_python_default ON)
endif()
option(VBIC_BUILD_PYTHON "Build the Python module vbic (pybind11)" ${vbic_python_default})

add_subdirectory(src)
if(VBIC_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(VBIC_BUILD_PYTHON)
  add_subdirectory(python)
endif()
# The analytic surfaces and meshes with known truth, shared by the tests, benchmarks and tools.
if(VBIC_BUILD_TESTS OR VBIC_BUILD_BENCH OR VBIC_BUILD_TOOLS)
  add_subdirectory(tests/support)
endif()
if(VBIC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VBIC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(VBIC_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

install(DIRECTORY include/vbic DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${VBIC_GENERATED_INCLUDE_DIR}/vbic/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vbic)
# The bundled targets, scenes and scenarios, and the figure script `vbic run` calls.
install(DIRECTORY data/targets data/scenes data/scenarios DESTINATION ${CMAKE_INSTALL_DATADIR}/vbic)
install(PROGRAMS tools/plot_run.py DESTINATION ${CMAKE_INSTALL_DATADIR}/vbic)
install(EXPORT vbicTargets NAMESPACE vbic:: FILE vbicTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vbic)
configure_package_config_file(cmake/vbicConfig.cmake.in
  ${PROJECT_BINARY_DIR}/vbicConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vbic)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vbicConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vbicConfig.cmake ${PROJECT_BINARY_DIR}/vbicConfigVersion.cmake
              cmake/VbicPCL.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vbic)
