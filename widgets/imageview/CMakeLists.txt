# The image view: linear HDR / EXR images with an exposure control, false colour for normal maps.
microdome_area_library(microdome_widgets imageview QT
  SOURCES image_view.cpp image_view.hpp
  DEPENDS Qt6::Widgets Qt6::Concurrent microdome_core_image microdome_core_util opencv_imgproc)
