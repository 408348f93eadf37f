%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.5425625842204079e+02, 0., 3.2250000000000000e+02, 0.,
       5.5425625842204079e+02, 2.3750000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -5.9999999999999998e-02, 0., 0., 0., 0. ]
rotation: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 9.5996102276688033e-01, 2.7504306816482238e-01,
       -5.3161503203407880e-02, 2.7970356713066008e-01,
       -9.3055880604749808e-01, 2.3627573515246827e-01,
       1.5516098180580378e-02, -2.4168495845198118e-01,
       -9.7023071047834530e-01 ]
translation: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -1.8965372260013805e+02, -1.5825498674287601e+01,
       4.8123599659467834e+02 ]
