# The mosaic view: a mosaic's tiles coloured by state over the stage travel or an overview image,
# the region drawn with the mouse (rectangle or polygon), zoom and pan (QPainter, no VTK).
microdome_area_library(microdome_widgets mosaicview QT
  SOURCES mosaic_view.cpp mosaic_view.hpp
  DEPENDS Qt6::Widgets)
