# The session panel: a session folder's conditions, provenance history and problems (read-only).
microdome_area_library(microdome_widgets session QT
  SOURCES session_panel.cpp session_panel.hpp
  DEPENDS Qt6::Widgets Qt6::Concurrent microdome_core_session microdome_core_util microdome_widgets_log)
