# Robot-vacuum forward camera (the simulator's default rig, voxmatch::sim::vacuumCamera()):
# 640x480, fx = fy = 320 px (about 90 deg horizontal field of view), slight barrel distortion,
# mounted 8 cm above the floor at the front of a 34 cm robot (16 cm ahead of its centre),
# looking straight ahead. Body frame: x forward, y left, z up, origin on the floor at the
# robot's centre. Pass your own rig with `voxmatch simulate --camera FILE`.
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
