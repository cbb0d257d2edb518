# The Relight view: a session's fit relit interactively (core/relight's cache and enhancement
# modes) or an RTI file (PTM / HSH) made elsewhere, the light dragged over a virtual hemisphere.
microdome_area_library(microdome_widgets relightview QT
  SOURCES relight_view.cpp relight_view.hpp
  DEPENDS microdome_core_relight microdome_core_export microdome_core_session microdome_core_svbrdf microdome_core_util
          Eigen3::Eigen opencv_core opencv_imgproc Qt6::Widgets Qt6::Concurrent)
