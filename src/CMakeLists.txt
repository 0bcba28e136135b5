add_library(voxmatch
  core/camera.cpp
  core/episode.cpp
  core/error.cpp
  core/summary.cpp
  core/trajectory.cpp
  core/transform.cpp
  io/atomic_file.cpp
  io/camera_yaml.cpp
  io/coco_json.cpp
  io/csv.cpp
  io/dataset.cpp
  calib/calibrate.cpp
  calib/check.cpp
  calib/extrinsic_refiner.cpp
  eval/metrics.cpp
  eval/comparison.cpp
  eval/explain.cpp
  eval/plot.cpp
  io/kitti.cpp
  io/objects_csv.cpp
  io/option_schema.cpp
  io/session.cpp
  io/text.cpp
  mining/frustum.cpp
  mining/miner.cpp
  mining/mining_options.cpp
  mining/pair_io.cpp
  mining/pair_set.cpp
  mining/polygon_miner.cpp
  mining/tracker.cpp
  mining/voxel_miner.cpp
  sim/coverage.cpp
  sim/detector.cpp
  sim/home.cpp
  sim/plot.cpp
  sim/pose_noise.cpp
  sim/random.cpp
  sim/scene.cpp
  sim/scene_io.cpp
  sim/simulator.cpp
  io/trajectory_io.cpp
)
add_library(voxmatch::voxmatch ALIAS voxmatch)
target_include_directories(voxmatch PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(voxmatch PUBLIC cxx_std_20)
# Boost.Geometry without its legacy rescaling policy (the default of later Boost releases;
# 1.74's rescaling also trips -Wmaybe-uninitialized), and quiet about the deprecated
# Boost headers that Boost.Geometry 1.74 itself includes.
target_compile_definitions(voxmatch PUBLIC BOOST_GEOMETRY_NO_ROBUSTNESS
                           BOOST_ALLOW_DEPRECATED_HEADERS)
target_compile_options(voxmatch PRIVATE ${VOXMATCH_WARNINGS})
target_link_libraries(voxmatch
  PUBLIC Eigen3::Eigen Boost::headers
  PRIVATE opencv_core opencv_calib3d opencv_imgproc opencv_imgcodecs yaml-cpp
          nlohmann_json::nlohmann_json TBB::tbb octomap octomath PkgConfig::PLPLOTCXX
          Ceres::ceres)
set_target_properties(voxmatch PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(TARGETS voxmatch EXPORT voxmatchTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
