# Builds libnartplan through cargo and installs it like a C library:
#
#   cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
#   cmake --build build
#   cmake --install build --prefix /usr/local
#
# installs include/nartplan.h and nartplan.hpp, lib/libnartplan.a,
# lib/libnartplan.so.MAJOR.MINOR.PATCH (SONAME libnartplan.so.MAJOR, set by
# ffi/build.rs) with its libnartplan.so.MAJOR and libnartplan.so links,
# lib/pkgconfig/nartplan.pc and the CMake package lib/cmake/nartplan/
# (imported targets nartplan::nartplan, shared, and nartplan::nartplan_static).
# See ffi/README.md. Cargo's target directory is NARTPLAN_CARGO_TARGET_DIR
# (default: $CARGO_TARGET_DIR if set, else <build>/cargo).
cmake_minimum_required(VERSION 3.21)

# The version is the header's (itself checked against Cargo.toml by tests/c/run.sh).
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/nartplan.h" _nart_version_lines
     REGEX "^#define NART_VERSION_(MAJOR|MINOR|PATCH) [0-9]+$")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "NART_VERSION_${_part} ([0-9]+)" _m "${_nart_version_lines}")
  set(_nart_${_part} "${CMAKE_MATCH_1}")
endforeach()
project(nartplan VERSION ${_nart_MAJOR}.${_nart_MINOR}.${_nart_PATCH} LANGUAGES C)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_program(CARGO cargo)
if(NOT CARGO)
  message(FATAL_ERROR "cargo not found: install Rust (https://rustup.rs) or set CARGO")
endif()
if(DEFINED ENV{CARGO_TARGET_DIR} AND NOT "$ENV{CARGO_TARGET_DIR}" STREQUAL "")
  set(_nart_default_target "$ENV{CARGO_TARGET_DIR}")
else()
  set(_nart_default_target "${CMAKE_CURRENT_BINARY_DIR}/cargo")
endif()
set(NARTPLAN_CARGO_TARGET_DIR "${_nart_default_target}" CACHE PATH "cargo's target directory")
set(NARTPLAN_CARGO_FEATURES "" CACHE STRING "extra cargo features of nartplan-ffi (e.g. small)")

set(_nart_out "${NARTPLAN_CARGO_TARGET_DIR}/release")
set(_nart_stage "${CMAKE_CURRENT_BINARY_DIR}/stage")
set(_nart_so_full "libnartplan.so.${PROJECT_VERSION}")
set(_nart_so_major "libnartplan.so.${PROJECT_VERSION_MAJOR}")

# One cargo call builds both libraries and prints the static library's
# system libraries (cargo replays the note when nothing is rebuilt).
add_custom_target(nartplan_cargo ALL
  COMMAND "${CMAKE_COMMAND}"
          "-DCARGO=${CARGO}"
          "-DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}"
          "-DTARGET_DIR=${NARTPLAN_CARGO_TARGET_DIR}"
          "-DFEATURES=${NARTPLAN_CARGO_FEATURES}"
          "-DSTAGE=${_nart_stage}"
          "-DSO_FULL=${_nart_so_full}"
          "-DSO_MAJOR=${_nart_so_major}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/ffi/cmake/cargo-build.cmake"
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  COMMENT "cargo rustc --release -p nartplan-ffi (libnartplan.a, libnartplan.so)"
  VERBATIM)

install(FILES include/nartplan.h include/nartplan.hpp
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
# The stage holds the real libraries and the symlinks (installed as links).
install(FILES "${_nart_stage}/libnartplan.a"
              "${_nart_stage}/${_nart_so_full}"
              "${_nart_stage}/${_nart_so_major}"
              "${_nart_stage}/libnartplan.so"
        DESTINATION "${CMAKE_INSTALL_LIBDIR}")

# pkg-config file: filled in at install time, so that `--prefix` is honoured.
set(_nart_pc_in "${CMAKE_CURRENT_SOURCE_DIR}/ffi/nartplan.pc.in")
install(CODE "
  set(PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
  set(LIBDIR \"\\\${prefix}/${CMAKE_INSTALL_LIBDIR}\")
  set(INCLUDEDIR \"\\\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}\")
  set(VERSION \"${PROJECT_VERSION}\")
  file(READ \"${_nart_stage}/native-static-libs.txt\" LIBS_PRIVATE)
  string(STRIP \"\${LIBS_PRIVATE}\" LIBS_PRIVATE)
  configure_file(\"${_nart_pc_in}\" \"${_nart_stage}/nartplan.pc\" @ONLY)
  file(INSTALL \"${_nart_stage}/nartplan.pc\"
       DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig\")
")

# CMake package. 0.x: a minor release may break the API (semver), so only
# the same MAJOR.MINOR satisfies a request: find_package(nartplan 0.1)
# accepts 0.1.x, not 0.2.0. (From 1.0 on this becomes SameMajorVersion.)
set(_nart_cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/nartplan")
write_basic_package_version_file(
  "${CMAKE_CURRENT_BINARY_DIR}/nartplanConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}"
  COMPATIBILITY SameMinorVersion)
set(NARTPLAN_SO_FULL "${_nart_so_full}")
set(NARTPLAN_SO_MAJOR "${_nart_so_major}")
set(NARTPLAN_CMAKE_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
set(NARTPLAN_CMAKE_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
configure_package_config_file(
  "${CMAKE_CURRENT_SOURCE_DIR}/ffi/cmake/nartplanConfig.cmake.in"
  "${CMAKE_CURRENT_BINARY_DIR}/nartplanConfig.cmake"
  INSTALL_DESTINATION "${_nart_cmake_dir}"
  PATH_VARS NARTPLAN_CMAKE_LIBDIR NARTPLAN_CMAKE_INCLUDEDIR)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/nartplanConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/nartplanConfigVersion.cmake"
              "${_nart_stage}/nartplanNativeLibs.cmake"
        DESTINATION "${_nart_cmake_dir}")
