# The tracking pipeline library (hdtrack::pipeline), then the hdtrack binary: app/ only wires
# the libraries; one file per subcommand.
add_subdirectory(pipeline)

add_executable(hdtrack
  main.cpp
  progress.cpp
  interrupt.cpp
  cmd_eval.cpp
  cmd_track.cpp
  cmd_train.cpp
  cmd_model_eval.cpp
  mocap_input.cpp
  cmd_segment.cpp
  cmd_synth.cpp
  synth_scene.cpp
  background_options.cpp
  gait_lab_outputs.cpp
  walk_camera.cpp
  cmd_calibrate.cpp
  cmd_demo.cpp
  flag_names.cpp
)
target_link_libraries(hdtrack PRIVATE hdtrack_pipeline hdtrack_core hdtrack_segmentation hdtrack_calibration hdtrack_render
  CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(hdtrack PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
hdtrack_build_speed(hdtrack PCH hdtrack_app_pch.h)
