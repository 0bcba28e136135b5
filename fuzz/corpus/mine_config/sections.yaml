method: voxel
max_depth_m: 0.7
voxel:
  voxel_size_m: 0.02
  carve: true
polygon:
  min_iou: 0.1
