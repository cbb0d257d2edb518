microdome_area_library(microdome_core calibration
  SOURCES slanted_edge.cpp deconvolution.cpp
  DEPENDS microdome_core_image microdome_core_util Eigen3::Eigen nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
