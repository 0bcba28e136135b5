image_width: 640
image_height: 480
camera_matrix:
  rows: 3
  cols: 3
  data: [320, 0, 320, 0, 320, 240, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.04, 0.008, 0, 0, 0]
body_from_camera:
  translation: [0.16, 0, 0.08]
  quaternion: [0.5, -0.5, 0.5, -0.5]  # x y z w
