# CMake package file of libnartplan in the build tree (the installed package
# is made by the top-level CMakeLists.txt, see ffi/README.md): provides the
# imported target nartplan::nartplan (the static library, its header and its
# system libraries) and nartplan::nartplan_static (the same).
#
#   find_package(nartplan 0.1 CONFIG REQUIRED PATHS <repo>/ffi/cmake)
#   target_link_libraries(app PRIVATE nartplan::nartplan)
#
# By default the library is looked for in the build tree next to this file
# (<repo>/target/release/libnartplan.a, or $CARGO_TARGET_DIR/release when that
# is set, built by `cargo build --release -p nartplan-ffi`) and the header in
# <repo>/include;
# set NARTPLAN_LIBRARY and NARTPLAN_INCLUDE_DIR to point elsewhere (e.g. a
# cross build: target/thumbv7em-none-eabihf/release/libnartplan.a).
get_filename_component(_nartplan_root "${CMAKE_CURRENT_LIST_DIR}/../.." ABSOLUTE)

if(NOT NARTPLAN_LIBRARY)
  if(DEFINED ENV{CARGO_TARGET_DIR} AND NOT "$ENV{CARGO_TARGET_DIR}" STREQUAL "")
    set(NARTPLAN_LIBRARY "$ENV{CARGO_TARGET_DIR}/release/libnartplan.a")
  else()
    set(NARTPLAN_LIBRARY "${_nartplan_root}/target/release/libnartplan.a")
  endif()
endif()
if(NOT NARTPLAN_INCLUDE_DIR)
  set(NARTPLAN_INCLUDE_DIR "${_nartplan_root}/include")
endif()
if(NOT EXISTS "${NARTPLAN_LIBRARY}")
  set(nartplan_FOUND FALSE)
  set(nartplan_NOT_FOUND_MESSAGE
      "${NARTPLAN_LIBRARY} not found: run `cargo build --release -p nartplan-ffi`")
  return()
endif()

# nartplan_VERSION comes from nartplanConfigVersion.cmake (find_package sets it).

if(NOT TARGET nartplan::nartplan)
  add_library(nartplan::nartplan STATIC IMPORTED)
  set_target_properties(nartplan::nartplan PROPERTIES
    IMPORTED_LOCATION "${NARTPLAN_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${NARTPLAN_INCLUDE_DIR}")
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    # The Rust standard library's system libraries (hosted builds only).
    set_property(TARGET nartplan::nartplan PROPERTY
      INTERFACE_LINK_LIBRARIES pthread dl m rt util)
    set_property(TARGET nartplan::nartplan PROPERTY
      INTERFACE_COMPILE_DEFINITIONS NART_HAS_HEAP)
  endif()
endif()
if(NOT TARGET nartplan::nartplan_static)
  add_library(nartplan::nartplan_static INTERFACE IMPORTED)
  set_property(TARGET nartplan::nartplan_static PROPERTY
    INTERFACE_LINK_LIBRARIES nartplan::nartplan)
endif()
set(nartplan_FOUND TRUE)
