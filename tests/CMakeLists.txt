# The tests mirror the modules: tests/<module>/ (core, render, segmentation, calibration,
# app) holds the test_<subject>.cpp files of that module, and each folder builds one
# GoogleTest executable named after the module (test_core, test_render, test_seg,
# test_calib, test_app). Three suites have an executable of their own: test_readers
# (tests/core/: bad input for every reader, core's and calibration's point files and
# boards), test_pipeline and test_real_clip (tests/app/: the pipeline library; the
# sidewalk clip with the annotation tools). A module's folder may drive the module
# through its hdtrack command (test_seg runs `hdtrack segment`, so the sanitizer's
# suites, scripts/sanitize.sh, keep covering it); tests/app/ holds the other commands'.
# Shared helpers (test_support.h, ...) stay in tests/, on every suite's include path;
# tests/bench/ is one Google Benchmark executable, hdtrack_bench (bench_*.cpp);
# tests/tools/ the annotation tools, tests/data/ their data. Every executable is built
# in the build's tests/ folder (build/release/tests/test_core, ...).
include(GoogleTest)

function(hdtrack_add_test_suite name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main Threads::Threads)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    HDTRACK_SHARED_DATA="${HDTRACK_SHARED_DATA}"
    HDTRACK_BINARY="$<TARGET_FILE:hdtrack>")
  add_dependencies(${name} hdtrack)
  # test_core builds the suites' precompiled header; the others reuse it.
  if(name STREQUAL "test_core")
    hdtrack_build_speed(${name} PCH hdtrack_test_pch.h)
  else()
    hdtrack_build_speed(${name} PCH_FROM test_core)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

hdtrack_add_test_suite(test_core
  core/test_skeleton.cpp
  core/test_camera.cpp
  core/test_video.cpp
  core/test_model.cpp
  core/test_mocap.cpp
  core/test_bvh_export.cpp
  core/test_track_csv.cpp
  core/test_metrics.cpp
  core/test_tracker.cpp
  core/test_gait.cpp
  core/test_augment.cpp
  core/test_body_build.cpp
  core/test_stats.cpp
)
target_link_libraries(test_core PRIVATE hdtrack_core nlohmann_json::nlohmann_json)

# The tracking pipeline library (app/pipeline) and the options checks.
hdtrack_add_test_suite(test_pipeline
  app/test_pipeline.cpp
)
target_link_libraries(test_pipeline PRIVATE hdtrack_pipeline)

hdtrack_add_test_suite(test_calib
  calibration/test_calib.cpp
  calibration/test_walk_calibration.cpp
)
target_link_libraries(test_calib PRIVATE hdtrack_calibration)

hdtrack_add_test_suite(test_render
  render/test_render_silhouette.cpp
  render/test_render_shaded.cpp
  render/test_render_workers.cpp
  render/test_varied_body.cpp
  render/test_shape_estimate.cpp
)
target_link_libraries(test_render PRIVATE hdtrack_render)
# render/test_render_workers.cpp drives the scorer's private worker processes directly.
target_include_directories(test_render PRIVATE ${PROJECT_SOURCE_DIR}/render/src)

hdtrack_add_test_suite(test_app
  app/test_cmd_eval.cpp
  app/test_cmd_track.cpp
  app/test_cmd_track_video.cpp
  app/test_cmd_train.cpp
  app/test_cmd_synth.cpp
  app/test_synth_scenes.cpp
  app/test_gait_lab.cpp
  app/test_interrupt.cpp
  app/test_cmd_calibrate_walk.cpp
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
hdtrack_build_speed(hdtrack_bench PCH_FROM hdtrack_core)

hdtrack_add_test_suite(test_seg
  segmentation/test_seg.cpp
  segmentation/test_seg_command.cpp
  segmentation/test_seg_estimate.cpp
)
target_link_libraries(test_seg PRIVATE hdtrack_segmentation nlohmann_json::nlohmann_json)

# The speed yardstick: MOG2's frame rate on a video's frames (scripts/speed_ratio.sh).
add_executable(hdtrack_mog2_rate bench/mog2_rate.cpp)
target_link_libraries(hdtrack_mog2_rate PRIVATE ${OpenCV_LIBS})
target_include_directories(hdtrack_mog2_rate PRIVATE ${OpenCV_INCLUDE_DIRS})

# Bad input for every reader (camera, BVH, CSVs, point files, videos, boards).
hdtrack_add_test_suite(test_readers
  core/test_readers.cpp
)
target_link_libraries(test_readers PRIVATE hdtrack_core hdtrack_calibration)

# Hand annotation of real clips and a track judged against them (tests/data/README.md):
# the tool (scripts/real_footage.sh) and the test of the sidewalk clip share the measure.
add_library(hdtrack_annotation_eval STATIC tools/annotation_eval.cpp)
target_link_libraries(hdtrack_annotation_eval PUBLIC hdtrack_core ${OpenCV_LIBS} PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(hdtrack_annotation_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools ${OpenCV_INCLUDE_DIRS})
add_executable(hdtrack_annotate tools/annotate.cpp)
target_link_libraries(hdtrack_annotate PRIVATE hdtrack_annotation_eval CLI11::CLI11)
hdtrack_build_speed(hdtrack_annotation_eval PCH_FROM hdtrack_core)
hdtrack_build_speed(hdtrack_annotate PCH_FROM hdtrack_core)

hdtrack_add_test_suite(test_real_clip
  app/test_real_clip.cpp
)
target_link_libraries(test_real_clip PRIVATE hdtrack_annotation_eval hdtrack_segmentation)
target_compile_definitions(test_real_clip PRIVATE
  HDTRACK_SIDEWALK_ANNOTATIONS="${CMAKE_CURRENT_SOURCE_DIR}/data/sidewalk_annotations.csv")
