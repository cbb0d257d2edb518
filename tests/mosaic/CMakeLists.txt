# core/mosaic: the mosaic folder, the plan, windows of a larger simulated object and simulated
# mosaics (docs/mosaic.md). Other parts of the mosaic have their own test executables.
microdome_add_test(NAME test_mosaic_plan
  SOURCES test_mosaic_plan.cpp test_mosaic_folder.cpp test_mosaic_simulate.cpp ${PROJECT_SOURCE_DIR}/tests/session/session_fixture.cpp
  LIBS microdome_core_mosaic microdome_core_sim microdome_core_session
  TIMEOUT 120)
# `microdome mosaic plan|status` through the CLI
microdome_add_test(NAME test_mosaic_cli
  SOURCES test_mosaic_cli.cpp ${PROJECT_SOURCE_DIR}/tests/session/session_fixture.cpp
  LIBS microdome_core_mosaic microdome_core_session LABELS cli TIMEOUT 120)
add_dependencies(test_mosaic_cli microdome)
