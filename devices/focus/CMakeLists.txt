# devices/focus: autofocus over a rig's Z stage and camera, and focus stacks (with the simulated
# rig's truth). QtCore only, driven through the blocking helpers like the capture engine; used by
# `microdome focus auto|stack`. docs/focus.md.
microdome_area_library(microdome_devices focus QT
  SOURCES focus_control.cpp focus_control.hpp
  DEPENDS microdome_devices_api microdome_devices_rig microdome_devices_sim microdome_devices_capture
          microdome_core_focus microdome_core_rig microdome_core_image microdome_core_util)
