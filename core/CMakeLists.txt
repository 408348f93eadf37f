# core: skeleton, mocap I/O, camera model, eigenspace, mixture, HMM,
# hierarchical model, tracker, metrics. Depends on no other hdtrack module.
add_library(hdtrack_core
  src/skeleton.cpp
  src/camera.cpp
  src/log.cpp
  src/video.cpp
  src/eigenspace.cpp
  src/mixture.cpp
  src/hmm.cpp
  src/hierarchical_model.cpp
  src/model_file.cpp
  src/bvh_parse.cpp
  src/mocap.cpp
  src/bvh_export.cpp
  src/track_csv.cpp
  src/trc_export.cpp
  src/joint_angles.cpp
  src/track_smoother.cpp
  src/projection.cpp
  src/metrics.cpp
  src/landmark_scorer.cpp
  src/tracker.cpp
  src/tracker_options.cpp
  src/gait.cpp
  src/augment.cpp
  src/body_build.cpp
  src/stature.cpp
  src/atomic_file.cpp
)
hdtrack_public_library(hdtrack_core core)
target_include_directories(hdtrack_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>)  # version.h
target_link_libraries(hdtrack_core PUBLIC Eigen3::Eigen ${OpenCV_LIBS})
target_include_directories(hdtrack_core PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(hdtrack_core PRIVATE nlohmann_json::nlohmann_json)
