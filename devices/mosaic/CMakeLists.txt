# devices/mosaic: the mosaic capture loop (MosaicCapture): each planned tile of a mosaic (core/mosaic)
# moved to on the stage's X and Y, focused, and captured through the capture engine as its own
# session, with the mosaic's journal; interrupted mosaics resume at the tile and frame where they
# stopped. QtCore only: `microdome mosaic capture` and the studio's Mosaic panel drive it alike.
microdome_area_library(microdome_devices mosaic QT
  SOURCES mosaic_capture.cpp mosaic_capture.hpp
  DEPENDS microdome_devices_api microdome_devices_rig microdome_devices_sim microdome_devices_capture
          microdome_devices_focus microdome_core_mosaic microdome_core_sim microdome_core_image microdome_core_session microdome_core_util Threads::Threads)
