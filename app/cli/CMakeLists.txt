# The headless CLI: one binary, subcommands. Each subcommand is a file commands/cmd_*.cpp that
# registers itself (see command.hpp); each benchmark is bench/bench_*.cpp (Google Benchmark).
file(GLOB _cmd_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
file(GLOB _bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
# bench_heightview.cpp renders the studio's height view: it is its own executable,
# microdome-bench-gui (Google Benchmark's main, the same options), so that the CLI loads no GUI
# libraries (they cost every run of it about 0.15 s and 30 MB).
list(REMOVE_ITEM _bench_sources ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_heightview.cpp)
if(TARGET microdome_widgets_heightview)
  add_executable(microdome-bench-gui bench/bench_heightview.cpp)
  target_link_libraries(microdome-bench-gui PRIVATE microdome_widgets_heightview benchmark::benchmark
                        benchmark::benchmark_main)
  microdome_target_warnings(microdome-bench-gui)
  vtk_module_autoinit(TARGETS microdome-bench-gui
    MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::RenderingFreeType VTK::RenderingUI)
endif()
add_executable(microdome main.cpp command.cpp qt_app.cpp ${_cmd_sources} ${_bench_sources})
target_include_directories(microdome PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(microdome PRIVATE microdome_core microdome_devices benchmark::benchmark)
microdome_target_warnings(microdome)
install(TARGETS microdome RUNTIME DESTINATION bin)
# MICRODOME_MPI: the distributed mosaic fit's reducer over Open MPI (the only code that includes mpi.h).
if(MICRODOME_MPI)
  target_sources(microdome PRIVATE mpi/mpi_reducer.cpp)
  target_link_libraries(microdome PRIVATE MPI::MPI_CXX)
  target_compile_definitions(microdome PRIVATE MICRODOME_MPI=1)
endif()
