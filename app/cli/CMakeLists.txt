# The headless CLI: one binary, subcommands. Each subcommand is a file commands/cmd_*.cpp that
# registers itself (see command.hpp); each benchmark is bench/bench_*.cpp (Google Benchmark).
file(GLOB _cmd_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
file(GLOB _bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
# bench_heightview.cpp renders the studio's height view: an object library of its own (the widgets'
# include paths stay out of the other sources), linked in when the widgets are built.
list(REMOVE_ITEM _bench_sources ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_heightview.cpp)
if(TARGET microdome_widgets_heightview)
  add_library(microdome_bench_heightview OBJECT bench/bench_heightview.cpp)
  target_link_libraries(microdome_bench_heightview PRIVATE microdome_widgets_heightview benchmark::benchmark)
  microdome_target_warnings(microdome_bench_heightview)
  vtk_module_autoinit(TARGETS microdome_bench_heightview
    MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::RenderingFreeType VTK::RenderingUI)
  list(APPEND _bench_objects microdome_bench_heightview)
endif()
add_executable(microdome main.cpp command.cpp qt_app.cpp ${_cmd_sources} ${_bench_sources})
target_include_directories(microdome PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(microdome PRIVATE microdome_core microdome_devices benchmark::benchmark ${_bench_objects})
microdome_target_warnings(microdome)
install(TARGETS microdome RUNTIME DESTINATION bin)
