# core/mosaic: mosaics of whole objects (docs/mosaic.md): the folder, the plan, simulated mosaics,
# stitching and the fit over all tiles. Every *.cpp of this folder is part of the area, so each
# part can add its files without editing this list. (Areas are added in alphabetical order: the
# targets named here that come later, e.g. registration or svbrdf, are resolved when CMake generates.)
file(GLOB _mosaic_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
microdome_area_library(microdome_core mosaic
  SOURCES ${_mosaic_sources}
  DEPENDS microdome_core_util microdome_core_image microdome_core_rig microdome_core_session microdome_core_sim
          microdome_core_height microdome_core_export microdome_core_svbrdf microdome_core_registration
          microdome_core_calibration Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
