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
