# Fuzz targets for every loader and parser (fuzz_target.hpp; docs/benchmarks.md, "Fuzzing").
# The ordinary build runs each target's seed corpus (tests/fuzz/<target>/) in test_fuzz_replay;
# MICRODOME_FUZZ (clang, configured by scripts/fuzz in build-fuzz with MICRODOME_ONLY=tests/fuzz)
# builds one libFuzzer executable per target, fuzz_<target>, on the loaders' own sources compiled
# with -fsanitize=fuzzer-no-link,address.
set(_fuzz_targets session_json rig_json capture_plan journal bases_json edit_list lp_file diligent_lists
    exr image_frame dome_replies zaber_reply)
# Replayed in the ordinary build only: fit.json's reader lives in core/svbrdf/session_fit.cpp, which
# needs most of core (registration, calibration, normals) and is left out of the fuzz build.
set(_fuzz_replay_only_targets fit_json)
set(_fuzz_target_sources)
foreach(_t IN LISTS _fuzz_targets _fuzz_replay_only_targets)
  list(APPEND _fuzz_target_sources ${CMAKE_CURRENT_SOURCE_DIR}/targets/fuzz_${_t}.cpp)
endforeach()

if(MICRODOME_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MICRODOME_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(_src ${PROJECT_SOURCE_DIR})
  add_library(md_fuzz_code STATIC
    fuzz_support.cpp
    ${_src}/core/util/atomic_file.cpp ${_src}/core/util/error.cpp ${_src}/core/util/json_util.cpp
    ${_src}/core/util/log.cpp ${_src}/core/util/progress.cpp
    ${_src}/core/image/exr_io.cpp ${_src}/core/image/image_io.cpp
    ${_src}/core/rig/rig.cpp ${_src}/core/rig/dome_layout.cpp ${_src}/core/rig/led_visibility.cpp
    ${_src}/core/session/session.cpp ${_src}/core/session/session_lock.cpp ${_src}/core/session/result_commit.cpp
    ${_src}/core/session/capture_plan.cpp ${_src}/core/session/journal.cpp
    ${_src}/core/importer/importer.cpp
    ${_src}/core/svbrdf/model.cpp ${_src}/core/relight/edits.cpp ${_src}/core/relight/render.cpp
    ${_src}/devices/dome/dome_codec.cpp ${_src}/devices/stage/zaber_protocol.cpp)
  target_include_directories(md_fuzz_code PUBLIC ${_src} ${PROJECT_BINARY_DIR}/generated ${_src}/tests)
  target_compile_definitions(md_fuzz_code PUBLIC MICRODOME_FUZZ_BUILD=1)
  target_compile_options(md_fuzz_code PUBLIC -fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer -g -O1)
  target_link_libraries(md_fuzz_code PUBLIC nlohmann_json::nlohmann_json OpenEXR::OpenEXR opencv_core opencv_imgproc
                        opencv_imgcodecs Eigen3::Eigen Qt6::Core Threads::Threads)
  foreach(_t IN LISTS _fuzz_targets)
    add_executable(fuzz_${_t} targets/fuzz_${_t}.cpp)
    target_link_libraries(fuzz_${_t} PRIVATE md_fuzz_code)
    target_link_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer,address)
  endforeach()
else()
  microdome_add_test(NAME test_fuzz_replay SOURCES test_fuzz_replay.cpp fuzz_support.cpp ${_fuzz_target_sources}
    LIBS microdome_core_session microdome_core_importer microdome_core_svbrdf microdome_core_relight
         microdome_devices_dome microdome_devices_stage)
  string(REPLACE ";" "," _fuzz_names "${_fuzz_targets};${_fuzz_replay_only_targets}")
  target_compile_definitions(test_fuzz_replay PRIVATE MICRODOME_FUZZ_TARGETS="${_fuzz_names}")
endif()
