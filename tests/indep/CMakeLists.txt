# The independent test renderer: written apart from core/sim and sharing no code with any
# of MicroDome (standard library and OpenCV only). md-indep-render writes DiLiGenT / .lp captures;
# md-indep-score scores a session made from one against the renderer's truth (it reads the
# session's EXR maps with core/image). Tests: the renderer's physics, and a small
# render -> import -> normals -> fit -> evaluate run (tests/indep/test_indep_pipeline.cpp).
add_library(md_indep_render STATIC indep_render.cpp)
target_include_directories(md_indep_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(md_indep_render PUBLIC opencv_core opencv_imgproc opencv_imgcodecs)
microdome_target_warnings(md_indep_render)
add_executable(md-indep-render indep_render_main.cpp)
target_link_libraries(md-indep-render PRIVATE md_indep_render)
microdome_target_warnings(md-indep-render)
add_executable(md-indep-score indep_score_main.cpp)
target_link_libraries(md-indep-score PRIVATE microdome_core_image microdome_core_util opencv_imgcodecs)
microdome_target_warnings(md-indep-score)

microdome_add_test(NAME test_indep_render SOURCES test_indep_render.cpp LIBS md_indep_render LABELS unit TIMEOUT 60)
microdome_add_test(NAME test_indep_pipeline SOURCES test_indep_pipeline.cpp
  LIBS md_indep_render microdome_core_util LABELS cli TIMEOUT 300)
add_dependencies(test_indep_pipeline microdome md-indep-render md-indep-score)
target_compile_definitions(test_indep_pipeline PRIVATE
  MD_INDEP_RENDER="$<TARGET_FILE:md-indep-render>" MD_INDEP_SCORE="$<TARGET_FILE:md-indep-score>")
