# render: cone-and-sphere body, the varied body of synthetic video, exact projected outlines, OSMesa silhouettes and
# scoring, shaded frames and overlays.
add_library(hdtrack_render
  src/body_model.cpp
  src/mesh.cpp
  src/outline.cpp
  src/gl.cpp
  src/polygon_gl.cpp
  src/silhouette.cpp
  src/scoring_workers.cpp
  src/shaded.cpp
  src/palette.cpp
  src/overlay.cpp
  src/view_camera.cpp
  src/varied_body.cpp
  src/board_images.cpp
)
hdtrack_public_library(hdtrack_render render)
hdtrack_build_speed(hdtrack_render PCH_FROM hdtrack_core)
target_link_libraries(hdtrack_render PUBLIC hdtrack_core PRIVATE PkgConfig::OSMESA Threads::Threads)
