# core/mosaic: the mosaic folder, the plan, windows of a larger simulated object and simulated
# mosaics (docs/mosaic.md). Other parts of the mosaic have their own test executables here.
microdome_add_test(NAME test_mosaic_plan
  SOURCES test_mosaic_plan.cpp test_mosaic_folder.cpp test_mosaic_simulate.cpp ${PROJECT_SOURCE_DIR}/tests/session/session_fixture.cpp
  LIBS microdome_core_mosaic microdome_core_sim microdome_core_session
  TIMEOUT 120)
