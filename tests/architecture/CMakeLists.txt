microdome_add_test(NAME test_architecture SOURCES test_layering.cpp LIBS microdome_core_util)
# The Qt header folder (the parent of QtCore's), so the test can tell a Qt Widgets or Qt Gui header
# in devices/ from a QtCore one by where it lives.
get_target_property(_qtcore_includes Qt6::Core INTERFACE_INCLUDE_DIRECTORIES)
set(_qt_include_root "")
foreach(_d IN LISTS _qtcore_includes)
  if(_d MATCHES "/QtCore$")
    get_filename_component(_qt_include_root "${_d}" DIRECTORY)
  endif()
endforeach()
target_compile_definitions(test_architecture PRIVATE MICRODOME_QT_INCLUDE_ROOT="${_qt_include_root}")
