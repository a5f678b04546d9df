add_library(dcuprl_eval depth_curve.cc episode_video.cc episodes_file.cc eval_policy.cc eval_summary.cc results_parts.cc evaluator.cc report.cc report_figures.cc report_model.cc report_render.cc report_seeds.cc seed_statistics.cc statistics.cc svg_plot.cc world_outline.cc)
target_link_libraries(dcuprl_eval PUBLIC dcuprl_agent PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)

add_executable(evaluate main_evaluate.cc)
target_link_libraries(evaluate PRIVATE dcuprl_eval opencv_core)
dcuprl_link_tcmalloc(evaluate)
set_target_properties(evaluate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
