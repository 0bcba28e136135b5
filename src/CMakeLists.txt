# The library, one static target per module in layer order (README: Modules), each linking
# the modules below it publicly and its third-party dependencies privately (their headers stay
# out of voxmatch's public headers, except Eigen and Boost.Geometry's, which the API uses).
# voxmatch::voxmatch is all of them.
function(voxmatch_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(voxmatch_${name} STATIC ${M_SOURCES})
  add_library(voxmatch::${name} ALIAS voxmatch_${name})
  set_target_properties(voxmatch_${name} PROPERTIES EXPORT_NAME ${name}
                                                    POSITION_INDEPENDENT_CODE ON)
  target_include_directories(voxmatch_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(voxmatch_${name} PUBLIC cxx_std_20)
  target_compile_options(voxmatch_${name} PRIVATE ${VOXMATCH_WARNINGS})
  target_link_libraries(voxmatch_${name} PUBLIC ${M_PUBLIC} PRIVATE ${M_PRIVATE})
  install(TARGETS voxmatch_${name} EXPORT voxmatchTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

voxmatch_module(core
  SOURCES
  core/camera.cpp
  core/episode.cpp
  core/error.cpp
  core/image_border.cpp
  core/in_order.cpp
  core/progress.cpp
  core/summary.cpp
  core/threads.cpp
  core/trajectory.cpp
  core/transform.cpp
  PUBLIC Eigen3::Eigen
  PRIVATE TBB::tbb)
# Ranks of an MPI job (or this process alone) and how work is shared among them.
voxmatch_module(dist
  SOURCES
  dist/assignment.cpp
  dist/cluster.cpp
  dist/spool.cpp
  PUBLIC voxmatch_core)
if(VOXMATCH_HAVE_MPI)
  target_link_libraries(voxmatch_dist PRIVATE MPI::MPI_C)
  target_compile_definitions(voxmatch_dist PRIVATE VOXMATCH_HAVE_MPI)
endif()
voxmatch_module(io
  SOURCES
  io/atomic_file.cpp
  io/camera_yaml.cpp
  io/coco_json.cpp
  io/crops.cpp
  io/csv.cpp
  io/dataset.cpp
  io/image_io.cpp
  io/kitti.cpp
  io/objects_csv.cpp
  io/option_schema.cpp
  io/session.cpp
  io/text.cpp
  io/trajectory_io.cpp
  PUBLIC voxmatch_core
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs PNG::PNG yaml-cpp nlohmann_json::nlohmann_json
          TBB::tbb)
voxmatch_module(sim
  SOURCES
  sim/appearance.cpp
  sim/birds_eye.cpp
  sim/coverage.cpp
  sim/detector.cpp
  sim/home.cpp
  sim/plot.cpp
  sim/pose_noise.cpp
  sim/random.cpp
  sim/renderer.cpp
  sim/scene.cpp
  sim/scene_io.cpp
  sim/simulator.cpp
  PUBLIC voxmatch_io
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json TBB::tbb)
voxmatch_module(mining
  SOURCES
  mining/frustum.cpp
  mining/miner.cpp
  mining/mining_options.cpp
  mining/pair_io.cpp
  mining/pair_set.cpp
  mining/polygon_miner.cpp
  mining/tracker.cpp
  mining/voxel_miner.cpp
  PUBLIC voxmatch_io Boost::headers
  PRIVATE octomap octomath nlohmann_json::nlohmann_json TBB::tbb)
# Boost.Geometry without its legacy rescaling policy (the default of later Boost releases;
# 1.74's rescaling also trips -Wmaybe-uninitialized), and quiet about the deprecated
# Boost headers that Boost.Geometry 1.74 itself includes.
target_compile_definitions(voxmatch_mining PUBLIC BOOST_GEOMETRY_NO_ROBUSTNESS
                           BOOST_ALLOW_DEPRECATED_HEADERS)
voxmatch_module(calib
  SOURCES
  calib/calibrate.cpp
  calib/check.cpp
  calib/drift_model.cpp
  calib/extrinsic_refiner.cpp
  calib/guided_matching.cpp
  calib/observability.cpp
  calib/problem.cpp
  PUBLIC voxmatch_mining
  PRIVATE Ceres::ceres nlohmann_json::nlohmann_json TBB::tbb)
voxmatch_module(eval
  SOURCES
  eval/comparison.cpp
  eval/explain.cpp
  eval/metrics.cpp
  eval/plot.cpp
  eval/table_chart.cpp
  PUBLIC voxmatch_mining voxmatch_sim voxmatch_dist
  PRIVATE PkgConfig::PLPLOTCXX yaml-cpp nlohmann_json::nlohmann_json)

# Self-supervised learning on crops (libtorch). Its own target, outside voxmatch::voxmatch, so
# that the library and its installed package do not depend on libtorch; the CLI links it.
add_library(voxmatch_ssl STATIC ssl/augment.cpp ssl/data.cpp ssl/linear_eval.cpp ssl/losses.cpp
                                ssl/model.cpp ssl/train.cpp)
add_library(voxmatch::ssl ALIAS voxmatch_ssl)
target_include_directories(voxmatch_ssl PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_compile_features(voxmatch_ssl PUBLIC cxx_std_20)
target_compile_options(voxmatch_ssl PRIVATE ${VOXMATCH_WARNINGS})
target_link_libraries(voxmatch_ssl PUBLIC voxmatch_eval voxmatch_sim torch
                                   PRIVATE nlohmann_json::nlohmann_json)

add_library(voxmatch INTERFACE)
add_library(voxmatch::voxmatch ALIAS voxmatch)
target_link_libraries(voxmatch INTERFACE voxmatch_core voxmatch_dist voxmatch_io voxmatch_sim voxmatch_mining
                                         voxmatch_calib voxmatch_eval)
install(TARGETS voxmatch EXPORT voxmatchTargets)
