datasets:
  - preset: tiny
    seed: 3
    homes: 1
    clutter: [sparse, cluttered]
  - path: data/kitti
    name: kitti
    mine_config: kitti_road.yaml
methods: [polygon, voxel]
max_depth_m: [0.5, 0.7]
voxel_size_m: [0.02]
carve: [true, false]
target_precision: 0.95
