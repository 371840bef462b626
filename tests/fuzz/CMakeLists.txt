# Fuzz targets of the readers of outside input, one tests/fuzz/<Name>Fuzz.cpp each exposing
# LLVMFuzzerTestOneInput (README.md here):
#
# - always: chute_fuzz_regressions, the same targets compiled plainly with a small main that
#   runs every file of corpus/<target>/ and regressions/<target>/ through its target, as the
#   ctest tests fuzz.<target>: the default suite replays the seeds and every kept crash;
# - with -DCHUTE_FUZZ=ON (clang only): one libFuzzer binary a target, chute_fuzz_<target>, built
#   with -fsanitize=fuzzer,address,undefined. They link chute_fuzz_lib, a second copy of the
#   chute_core and chute_app sources compiled with -fsanitize=fuzzer-no-link,address,undefined,
#   so that the readers are instrumented (coverage and sanitizers) while chute, chute_tests and
#   the benchmarks of the same build folder stay as they are; one configure, no global flags.
#   tools/run-fuzz.sh builds just these targets in build-fuzz and runs each for a while.

# name:source pairs; the name is the ctest suffix, the corpus folder and the binary's suffix.
set(CHUTE_FUZZ_TARGETS
    lammps_data:LammpsDataFuzz.cpp
    settings:SettingsFuzz.cpp
    checkpoint:CheckpointFuzz.cpp
    snapshot:SnapshotFuzz.cpp
    row_file:RowFileFuzz.cpp)

option(CHUTE_FUZZ "Build the libFuzzer binaries of tests/fuzz (clang only)" OFF)

set(chute_fuzz_list "")
set(chute_fuzz_replays "")
foreach(entry IN LISTS CHUTE_FUZZ_TARGETS)
  string(REPLACE ":" ";" pair "${entry}")
  list(GET pair 0 name)
  list(GET pair 1 source)
  string(APPEND chute_fuzz_list "CHUTE_FUZZ_TARGET(${name})\n")
  # The plain copy for the replay: LLVMFuzzerTestOneInput renamed, so that all targets share
  # one executable.
  add_library(chute_fuzz_replay_${name} OBJECT ${source})
  target_compile_definitions(chute_fuzz_replay_${name}
                             PRIVATE LLVMFuzzerTestOneInput=chute_fuzz_replay_${name})
  target_link_libraries(chute_fuzz_replay_${name} PRIVATE chute_app)
  list(APPEND chute_fuzz_replays chute_fuzz_replay_${name})
endforeach()

file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fuzz_targets.inc CONTENT "${chute_fuzz_list}")
add_executable(chute_fuzz_regressions RegressionMain.cpp)
target_include_directories(chute_fuzz_regressions PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(chute_fuzz_regressions PRIVATE ${chute_fuzz_replays} chute_app chute_warnings)

foreach(entry IN LISTS CHUTE_FUZZ_TARGETS)
  string(REPLACE ":" ";" pair "${entry}")
  list(GET pair 0 name)
  add_test(NAME fuzz.${name}
           COMMAND chute_fuzz_regressions ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  # A hang is a failure too.
  set_tests_properties(fuzz.${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
endforeach()

if(CHUTE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "chute: CHUTE_FUZZ needs clang++ (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(chute_fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer -g)
  add_library(chute_fuzz_lib STATIC ${CHUTE_LIB_SOURCES} ${CHUTE_APP_SOURCES})
  # What chute_core and chute_app give their users, taken from them so that the copy follows
  # them; toml++ header-only, so that its parser is instrumented too.
  get_target_property(chute_fuzz_defs chute_core INTERFACE_COMPILE_DEFINITIONS)
  get_target_property(chute_fuzz_core_deps chute_core INTERFACE_LINK_LIBRARIES)
  get_target_property(chute_fuzz_app_deps chute_app INTERFACE_LINK_LIBRARIES)
  list(REMOVE_ITEM chute_fuzz_core_deps PkgConfig::TOMLPP)
  list(REMOVE_ITEM chute_fuzz_app_deps chute_core)
  target_include_directories(chute_fuzz_lib PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}
                             ${CMAKE_CURRENT_SOURCE_DIR})
  if(TOMLPP_INCLUDE_DIRS)
    target_include_directories(chute_fuzz_lib SYSTEM PUBLIC ${TOMLPP_INCLUDE_DIRS})
  endif()
  target_compile_definitions(chute_fuzz_lib PUBLIC ${chute_fuzz_defs} TOML_HEADER_ONLY=1)
  target_link_libraries(chute_fuzz_lib PUBLIC ${chute_fuzz_core_deps} ${chute_fuzz_app_deps})
  target_compile_options(chute_fuzz_lib PUBLIC ${chute_fuzz_flags})
  foreach(entry IN LISTS CHUTE_FUZZ_TARGETS)
    string(REPLACE ":" ";" pair "${entry}")
    list(GET pair 0 name)
    list(GET pair 1 source)
    add_executable(chute_fuzz_${name} ${source})
    target_link_libraries(chute_fuzz_${name} PRIVATE chute_fuzz_lib)
    target_link_options(chute_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()
