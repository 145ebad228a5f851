# Version file of the build-tree package (ffi/cmake/nartplanConfig.cmake), so
# that find_package(nartplan 0.1 CONFIG PATHS <repo>/ffi/cmake) works. The
# version is the header's (include/nartplan.h, checked against Cargo.toml by
# tests/c/run.sh). Compatibility as the installed package's
# (write_basic_package_version_file, SameMinorVersion): 0.x, a minor release
# may break the API, so a request for 0.1 accepts 0.1.x only.
file(STRINGS "${CMAKE_CURRENT_LIST_DIR}/../../include/nartplan.h" _nart_lines
     REGEX "^#define NART_VERSION_(MAJOR|MINOR|PATCH) [0-9]+$")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "NART_VERSION_${_part} ([0-9]+)" _m "${_nart_lines}")
  set(_nart_${_part} "${CMAKE_MATCH_1}")
endforeach()
set(PACKAGE_VERSION "${_nart_MAJOR}.${_nart_MINOR}.${_nart_PATCH}")

if(PACKAGE_FIND_VERSION_RANGE)
  # A range: compatible if the version is inside it.
  if((PACKAGE_FIND_VERSION_RANGE_MIN STREQUAL "INCLUDE" AND PACKAGE_VERSION VERSION_LESS PACKAGE_FIND_VERSION_MIN)
     OR (PACKAGE_FIND_VERSION_RANGE_MAX STREQUAL "INCLUDE" AND PACKAGE_VERSION VERSION_GREATER PACKAGE_FIND_VERSION_MAX)
     OR (PACKAGE_FIND_VERSION_RANGE_MAX STREQUAL "EXCLUDE" AND PACKAGE_VERSION VERSION_GREATER_EQUAL PACKAGE_FIND_VERSION_MAX))
    set(PACKAGE_VERSION_COMPATIBLE FALSE)
  else()
    set(PACKAGE_VERSION_COMPATIBLE TRUE)
  endif()
elseif(PACKAGE_VERSION VERSION_LESS PACKAGE_FIND_VERSION)
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
elseif(PACKAGE_FIND_VERSION_MAJOR STREQUAL _nart_MAJOR AND PACKAGE_FIND_VERSION_MINOR STREQUAL _nart_MINOR)
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
  if(PACKAGE_FIND_VERSION STREQUAL PACKAGE_VERSION)
    set(PACKAGE_VERSION_EXACT TRUE)
  endif()
else()
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
endif()
