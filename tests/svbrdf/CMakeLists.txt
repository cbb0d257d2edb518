microdome_add_test(NAME test_svbrdf
  SOURCES test_svbrdf_model.cpp test_svbrdf_fit.cpp test_fit_options.cpp
  LIBS microdome_core_svbrdf microdome_core_session microdome_core_rig
  TIMEOUT 300)
if(TARGET microdome_core_sim AND TARGET microdome_core_normals)
  microdome_add_test(NAME test_svbrdf_sim
    SOURCES test_svbrdf_sim.cpp
    LIBS microdome_core_svbrdf microdome_core_sim microdome_core_normals microdome_core_session microdome_core_image
    TIMEOUT 600)
endif()
if(TARGET microdome_core_sim AND TARGET microdome_core_normals AND TARGET microdome_core_relight)
  # md-fit-diag: hand-run diagnostics of the fit (docs/svbrdf-fit.md "Diagnosing a fit"), not a test.
  add_executable(md-fit-diag fit_diag_main.cpp)
  target_link_libraries(md-fit-diag PRIVATE microdome_core_svbrdf microdome_core_relight microdome_core_sim microdome_core_normals
    microdome_core_session microdome_core_image)
  target_include_directories(md-fit-diag PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  microdome_target_warnings(md-fit-diag)
endif()
# fit, render and simulate refusing bad requests through the CLI
microdome_add_test(NAME test_fit_cli SOURCES test_fit_cli.cpp
  LIBS microdome_core_util opencv_imgcodecs LABELS cli TIMEOUT 300)
add_dependencies(test_fit_cli microdome)
