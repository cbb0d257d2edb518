microdome_area_library(microdome_core export
  SOURCES export.cpp options.cpp pbr.cpp gltf.cpp ptm.cpp ptm_dzi.cpp report.cpp
  DEPENDS microdome_core_util microdome_core_image microdome_core_session microdome_core_svbrdf microdome_core_relight
          opencv_core opencv_imgproc opencv_imgcodecs)
