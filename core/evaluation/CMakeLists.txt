# core/evaluation: image metrics (always), the Table 2 protocol, ground-truth comparisons and the
# experiments (need core/svbrdf, core/sim and core/relight). docs/evaluation.md
set(_eval_sources image_metrics.cpp)
set(_eval_deps microdome_core_util opencv_core opencv_imgproc)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../svbrdf/CMakeLists.txt AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../sim/CMakeLists.txt
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../normals/CMakeLists.txt
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../height/CMakeLists.txt)
  list(APPEND _eval_sources brdf_compare.cpp fit_evaluation.cpp ground_truth.cpp experiments.cpp pixel_inspection.cpp)
  list(APPEND _eval_deps microdome_core_height microdome_core_relight microdome_core_svbrdf microdome_core_sim microdome_core_normals microdome_core_session
       microdome_core_image Eigen3::Eigen)
endif()
microdome_area_library(microdome_core evaluation SOURCES ${_eval_sources} DEPENDS ${_eval_deps})
