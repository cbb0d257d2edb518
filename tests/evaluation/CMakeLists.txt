microdome_add_test(NAME test_image_metrics SOURCES test_image_metrics.cpp LIBS microdome_core_evaluation)
if(TARGET microdome_core_relight AND TARGET microdome_core_sim)
  microdome_add_test(NAME test_brdf_compare SOURCES test_brdf_compare.cpp LIBS microdome_core_evaluation)
  microdome_add_test(NAME test_fit_evaluation SOURCES test_fit_evaluation.cpp LIBS microdome_core_evaluation TIMEOUT 600)
endif()
# evaluate on an imported session with true normals and no material map
microdome_add_test(NAME test_evaluate_imported SOURCES test_evaluate_imported.cpp
  LIBS microdome_core_util opencv_imgcodecs LABELS cli TIMEOUT 120)
add_dependencies(test_evaluate_imported microdome)
