# The live view: a camera's stream with zoom, histogram, clipped pixels, focus measure, exposure and
# gain, snapshots. The display conversion (frame_converter.hpp) is header-only so `microdome bench`
# can time it.
microdome_area_library(microdome_widgets liveview QT
  SOURCES live_view.cpp live_view.hpp frame_converter.hpp
  DEPENDS Qt6::Widgets Qt6::Concurrent microdome_devices_api microdome_core_image microdome_core_util
          opencv_core opencv_imgproc opencv_imgcodecs)
