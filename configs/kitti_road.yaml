# Mining options for KITTI tracking sessions (voxmatch import-kitti): a car on a road.
#
# The road lies 0.93 m below the OXTS unit (the body origin, KITTI's setup sheet), under each
# frame: the world frame of a sequence is the body at frame 0, and the road climbs or falls up
# to 10 m away from that level over a drive, so the floor follows the body.
floor_z_m: -0.93
floor_below_body: true
min_frame_gap: 1
voxel:
  voxel_size_m: 0.25   # results are flat from 0.2 to 0.5 m (docs/benchmarks.md); 0.25 is cheap
  near_m: 1.0
  max_object_height_m: 2.5   # cars, vans, people
  # The floor-contact bound needs the floor to within a few centimetres: at 20 m the ray to a
  # car's contact descends 4-5°, so 10 cm of road height moves the contact by more than a
  # metre. The road is not that flat in the world frame: leave the bound off.
  floor_contact: false
  # Tracks (docs/method.md): boxes of one car overlap from frame to frame at 10 Hz, so a 2D
  # tracker links them with no depth at all; supported voxels join tracks across occlusions.
  # Chosen by benchmarks/kitti_cv.sh on sequences 0000-0005 (per-fold held-out figures in
  # docs/benchmarks.md).
  track: true
  track_min_iou: 0.3
  track_max_frame_gap: 3
  track_support: 0.8
  min_score: 0.3
  # The score these settings were chosen with: shared voxels alone, with carving (the home
  # defaults' agreement factors were chosen on simulated homes, not on roads).
  carve: true
  height_agreement_power: 0
  label_mismatch_factor: 1
  frame_exclusivity_power: 0
  neighbourhood_agreement_power: 0
  position_agreement_sigma_m: 0
  completion_weight: 0
