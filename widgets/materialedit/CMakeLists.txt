# The Material editor: the fit's material edits (core/relight/edits.hpp) as undoable commands, kept in
# SESSION/results/edits.json (the format of `microdome render --edit`), the edited SVBRDF handed out
# for live relighting.
microdome_area_library(microdome_widgets materialedit QT
  SOURCES material_editor.cpp material_editor.hpp
  DEPENDS microdome_core_relight microdome_core_session microdome_core_svbrdf microdome_core_util
          Eigen3::Eigen opencv_core Qt6::Widgets Qt6::Concurrent)
