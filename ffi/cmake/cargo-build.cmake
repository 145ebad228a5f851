# Build step of the top-level CMakeLists.txt (run with cmake -P): builds
# libnartplan.a and libnartplan.so with one `cargo rustc` call, records the
# static library's system libraries (rustc's native-static-libs note) for
# nartplan.pc and the CMake package, and stages the files to install:
#   STAGE/libnartplan.a, STAGE/SO_FULL (the .so), STAGE/SO_MAJOR -> SO_FULL,
#   STAGE/libnartplan.so -> SO_MAJOR, STAGE/native-static-libs.txt,
#   STAGE/nartplanNativeLibs.cmake.
# Inputs: CARGO, SOURCE_DIR, TARGET_DIR, FEATURES, STAGE, SO_FULL, SO_MAJOR.
set(_args rustc --release -p nartplan-ffi --lib --crate-type staticlib,cdylib)
if(FEATURES)
  list(APPEND _args --features "${FEATURES}")
endif()
list(APPEND _args -- --print native-static-libs)
execute_process(
  COMMAND "${CMAKE_COMMAND}" -E env "CARGO_TARGET_DIR=${TARGET_DIR}" "${CARGO}" ${_args}
  WORKING_DIRECTORY "${SOURCE_DIR}"
  RESULT_VARIABLE _rc
  ERROR_VARIABLE _err)
message("${_err}")
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "cargo ${_args} failed (${_rc})")
endif()
string(REGEX MATCH "native-static-libs: ([^\n]*)" _m "${_err}")
set(_libs "${CMAKE_MATCH_1}")
string(STRIP "${_libs}" _libs)
if(_libs STREQUAL "")
  message(FATAL_ERROR "rustc did not print native-static-libs")
endif()

file(MAKE_DIRECTORY "${STAGE}")
set(_out "${TARGET_DIR}/release")
file(COPY_FILE "${_out}/libnartplan.a" "${STAGE}/libnartplan.a" ONLY_IF_DIFFERENT)
file(COPY_FILE "${_out}/libnartplan.so" "${STAGE}/${SO_FULL}" ONLY_IF_DIFFERENT)
file(CREATE_LINK "${SO_FULL}" "${STAGE}/${SO_MAJOR}" SYMBOLIC)
file(CREATE_LINK "${SO_MAJOR}" "${STAGE}/libnartplan.so" SYMBOLIC)
file(WRITE "${STAGE}/native-static-libs.txt" "${_libs}\n")

# The same libraries as a CMake list of names (-lm -> m) for the static target.
separate_arguments(_flags UNIX_COMMAND "${_libs}")
set(_names "")
foreach(_f IN LISTS _flags)
  string(REGEX REPLACE "^-l" "" _f "${_f}")
  list(APPEND _names "${_f}")
endforeach()
file(WRITE "${STAGE}/nartplanNativeLibs.cmake"
  "# The system libraries libnartplan.a needs (rustc --print native-static-libs).\n"
  "set(NARTPLAN_NATIVE_STATIC_LIBS \"${_names}\")\n")
