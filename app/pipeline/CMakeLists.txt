# The tracking pipeline as a library (hdtrack::pipeline): a TrackSession takes frames one
# at a time and returns tracked rows; observers for silhouettes (segmentation + render) and
# 2D landmarks, and the outputs. `hdtrack track` only binds its options to it.
add_library(hdtrack_pipeline
  src/track_session.cpp
  src/frame_observer.cpp
  src/track_outputs.cpp
  src/shape_file.cpp
)
hdtrack_public_library(hdtrack_pipeline pipeline)
hdtrack_build_speed(hdtrack_pipeline PCH_FROM hdtrack_core)
target_link_libraries(hdtrack_pipeline PUBLIC hdtrack_core hdtrack_segmentation hdtrack_render
  PRIVATE nlohmann_json::nlohmann_json)
