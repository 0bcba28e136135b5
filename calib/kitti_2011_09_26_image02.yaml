# KITTI 2011-09-26 rig, image_02 (left colour camera), rectified: K from P2, no distortion.
# body = OXTS/IMU frame (x forward, y left, z up); body_from_camera =
# inverse(R0_rect * Tr_velo_to_cam * Tr_imu_to_velo) * inverse(translation(K^-1 P2[:,3])).
# Camera part as written by `voxmatch import-kitti` from calib/2011_09_26.txt of the KITTI Vision Benchmark
# Suite (Geiger, Lenz, Urtasun, CVPR 2012), CC BY-NC-SA 3.0.
image_width: 1242
image_height: 375
camera_matrix:
  rows: 3
  cols: 3
  data: [721.5377, 0, 609.5593, 0, 721.5377, 172.854, 0, 0, 1]
distortion_model: none
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0, 0, 0, 0, 0]
body_from_camera:
  translation: [1.0804993980952786, -0.25004455699435396, 0.7292838829225231]
  quaternion: [-0.49920862220656226, 0.49657271749672105, -0.5029077079170824, 0.5012884649282627]  # x y z w
