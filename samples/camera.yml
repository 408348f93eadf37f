%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.5425625842204079e+02, 0., 3.1950000000000000e+02, 0.,
       5.5425625842204079e+02, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
rotation: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 9.9999793419817817e-01, 2.0326336059750313e-03, 0., 0., 0.,
       -1., -2.0326336059750313e-03, 9.9999793419817817e-01, 0. ]
translation: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 7.6745055668309817e+02, 875., 3.3663117136378310e+03 ]
