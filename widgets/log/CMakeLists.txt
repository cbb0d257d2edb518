# The log panel: shows md::log messages from every module (queued onto the GUI thread).
microdome_area_library(microdome_widgets log QT
  SOURCES log_panel.cpp log_panel.hpp core_text.cpp core_text.hpp
  DEPENDS Qt6::Widgets microdome_core_util)
