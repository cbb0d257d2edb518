microdome_area_library(microdome_core calibration
  SOURCES slanted_edge.cpp colour_chart.cpp colour_correction.cpp deconvolution.cpp calibration_file.cpp
  DEPENDS microdome_core_image microdome_core_session microdome_core_util microdome_core_rig microdome_core_color Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
