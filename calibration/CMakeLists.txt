# calibration: checkerboard corners, Tsai's method (coplanar and non-coplanar, full
# non-linear refinement, several views), Zhang's method through OpenCV, error measures.
add_library(hdtrack_calibration
  src/point_pairs.cpp
  src/error_measures.cpp
  src/tsai_linear.cpp
  src/tsai_refine.cpp
  src/tsai.cpp
  src/tsai_willson.cpp
  src/checkerboard.cpp
  src/zhang.cpp
  src/calibrate.cpp
  src/walk_calibration.cpp
)
hdtrack_public_library(hdtrack_calibration calibration)
hdtrack_build_speed(hdtrack_calibration PCH_FROM hdtrack_core)
target_link_libraries(hdtrack_calibration PUBLIC hdtrack_core)
