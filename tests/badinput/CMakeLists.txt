# The bad-input catalogue: one row per case (input, exit code, message), run through the CLI.
microdome_add_test(NAME test_bad_input SOURCES test_bad_input.cpp ${PROJECT_SOURCE_DIR}/tests/session/session_fixture.cpp
  LIBS microdome_core_calibration microdome_core_session microdome_core_image opencv_imgcodecs LABELS cli TIMEOUT 120)
add_dependencies(test_bad_input microdome)
