# Mining options for `voxmatch calibrate` on KITTI: the road options of kitti_road.yaml, and
# stricter pairs (min_score 0.6), since a landmark joining two parked cars pulls the estimate.
floor_z_m: -0.93
floor_below_body: true
min_frame_gap: 1
voxel:
  voxel_size_m: 0.25
  near_m: 1.0
  max_object_height_m: 2.5
  floor_contact: false
  min_score: 0.6
