# One GoogleTest executable per module (test_<module>_*.cpp), registered with CTest,
# and one Google Benchmark executable, hdtrack_bench (bench/bench_*.cpp).
include(GoogleTest)

function(hdtrack_add_test_suite name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main Threads::Threads)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    HDTRACK_SHARED_DATA="${HDTRACK_SHARED_DATA}"
    HDTRACK_BINARY="$<TARGET_FILE:hdtrack>")
  add_dependencies(${name} hdtrack)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

hdtrack_add_test_suite(test_core
  test_skeleton.cpp
  test_camera.cpp
  test_video.cpp
  test_model.cpp
  test_mocap.cpp
  test_bvh_export.cpp
  test_track_csv.cpp
  test_metrics.cpp
  test_tracker.cpp
  test_gait.cpp
  test_augment.cpp
  test_body_build.cpp
  test_stats.cpp
)
target_link_libraries(test_core PRIVATE hdtrack_core nlohmann_json::nlohmann_json)

# The tracking pipeline library (app/pipeline) and the options checks.
hdtrack_add_test_suite(test_pipeline
  test_pipeline.cpp
)
target_link_libraries(test_pipeline PRIVATE hdtrack_pipeline)

hdtrack_add_test_suite(test_calib
  test_calib.cpp
  test_walk_calibration.cpp
)
target_link_libraries(test_calib PRIVATE hdtrack_calibration)

hdtrack_add_test_suite(test_render
  test_render_silhouette.cpp
  test_render_shaded.cpp
  test_render_workers.cpp
  test_varied_body.cpp
)
target_link_libraries(test_render PRIVATE hdtrack_render)
# test_render_workers.cpp drives the scorer's private worker processes directly.
target_include_directories(test_render PRIVATE ${PROJECT_SOURCE_DIR}/render/src)

hdtrack_add_test_suite(test_app
  test_cmd_eval.cpp
  test_cmd_track.cpp
  test_cmd_track_video.cpp
  test_cmd_train.cpp
  test_cmd_synth.cpp
  test_gait_lab.cpp
  test_interrupt.cpp
  test_cmd_calibrate_walk.cpp
)
target_link_libraries(test_app PRIVATE hdtrack_core hdtrack_render hdtrack_calibration nlohmann_json::nlohmann_json)

add_executable(hdtrack_bench
  bench/bench_main.cpp
  bench/bench_render.cpp
  bench/bench_mocap.cpp
  bench/bench_model.cpp
  bench/bench_seg.cpp
)
target_link_libraries(hdtrack_bench PRIVATE hdtrack_core hdtrack_segmentation hdtrack_calibration hdtrack_render
  benchmark::benchmark Threads::Threads)
target_include_directories(hdtrack_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(hdtrack_bench PRIVATE HDTRACK_SHARED_DATA="${HDTRACK_SHARED_DATA}")

hdtrack_add_test_suite(test_seg
  test_seg.cpp
  test_seg_command.cpp
  test_seg_estimate.cpp
)
target_link_libraries(test_seg PRIVATE hdtrack_segmentation nlohmann_json::nlohmann_json)

# The speed yardstick: MOG2's frame rate on a video's frames (scripts/speed_ratio.sh).
add_executable(hdtrack_mog2_rate bench/mog2_rate.cpp)
target_link_libraries(hdtrack_mog2_rate PRIVATE ${OpenCV_LIBS})
target_include_directories(hdtrack_mog2_rate PRIVATE ${OpenCV_INCLUDE_DIRS})

# Bad input for every reader (camera, BVH, CSVs, point files, videos, boards).
hdtrack_add_test_suite(test_readers
  test_readers.cpp
)
target_link_libraries(test_readers PRIVATE hdtrack_core hdtrack_calibration)
