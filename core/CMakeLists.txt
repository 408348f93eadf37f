# core: the model of a walking person and everything that does not draw or segment.
# Depends on no other hdtrack module. Sources and public headers are grouped alike
# (src/<group>/x.cpp, include/hdtrack/core/<group>/x.h):
#   body/      skeleton, camera, projection, body builds, stature
#   io/        motion capture (BVH), BVH/TRC export, track CSVs, video, model files
#   model/     eigenspace, mixture, HMM, hierarchical model, augmentation, procedural gait
#   tracking/  tracker and its options, scorers' interfaces, smoother, metrics, joint angles
#   util/      errors, log, statistics, atomic files, option checks
add_library(hdtrack_core
  src/body/skeleton.cpp
  src/body/camera.cpp
  src/body/projection.cpp
  src/body/body_build.cpp
  src/body/person_shape.cpp
  src/body/stature.cpp
  src/io/video.cpp
  src/io/model_file.cpp
  src/io/bvh_parse.cpp
  src/io/mocap.cpp
  src/io/bvh_export.cpp
  src/io/track_csv.cpp
  src/io/trc_export.cpp
  src/model/eigenspace.cpp
  src/model/mixture.cpp
  src/model/hmm.cpp
  src/model/hierarchical_model.cpp
  src/model/gait.cpp
  src/model/augment.cpp
  src/tracking/joint_angles.cpp
  src/tracking/track_smoother.cpp
  src/tracking/metrics.cpp
  src/tracking/landmark_scorer.cpp
  src/tracking/tracker.cpp
  src/tracking/shape_estimate.cpp
  src/tracking/tracker_options.cpp
  src/util/log.cpp
  src/util/atomic_file.cpp
)
hdtrack_public_library(hdtrack_core core)
hdtrack_build_speed(hdtrack_core PCH hdtrack_pch.h)  # the libraries' precompiled header
target_include_directories(hdtrack_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>)  # version.h
target_include_directories(hdtrack_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)  # util/text_table.h
target_link_libraries(hdtrack_core PUBLIC Eigen3::Eigen ${OpenCV_LIBS})
target_include_directories(hdtrack_core PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(hdtrack_core PRIVATE nlohmann_json::nlohmann_json)
