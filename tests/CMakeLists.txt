include(GoogleTest)

add_executable(voxmatch_tests
  test_util.cpp
  core/camera_test.cpp
  core/episode_test.cpp
  core/id_index_test.cpp
  core/error_test.cpp
  core/image_border_test.cpp
  core/in_order_test.cpp
  core/progress_test.cpp
  core/summary_test.cpp
  core/threads_test.cpp
  core/trajectory_test.cpp
  core/transform_test.cpp
  dist/assignment_test.cpp
  dist/cluster_test.cpp
  dist/spool_test.cpp
  io/atomic_file_test.cpp
  io/camera_yaml_test.cpp
  io/coco_json_test.cpp
  io/crops_test.cpp
  io/csv_test.cpp
  io/dataset_test.cpp
  io/image_io_test.cpp
  io/kitti_test.cpp
  io/session_test.cpp
  io/text_test.cpp
  io/trajectory_io_test.cpp
  calib/calibrate_test.cpp
  calib/check_test.cpp
  calib/extrinsic_refiner_test.cpp
  calib/observability_test.cpp
  eval/comparison_test.cpp
  eval/explain_test.cpp
  eval/metrics_test.cpp
  eval/plot_test.cpp
  eval/table_chart_test.cpp
  io/objects_csv_test.cpp
  io/option_schema_test.cpp
  mining/frustum_test.cpp
  mining/miner_test.cpp
  mining/mining_options_test.cpp
  mining/pair_io_test.cpp
  mining/pair_set_test.cpp
  mining/polygon_miner_test.cpp
  mining/tracker_test.cpp
  mining/voxel_miner_test.cpp
  sim/appearance_test.cpp
  sim/birds_eye_test.cpp
  sim/coverage_test.cpp
  sim/detector_test.cpp
  sim/home_test.cpp
  sim/plot_test.cpp
  sim/pose_noise_test.cpp
  sim/random_test.cpp
  sim/renderer_test.cpp
  sim/scene_io_test.cpp
  sim/scene_test.cpp
  sim/simulator_test.cpp
  apps/cli_test.cpp
  apps/map_output_test.cpp
  apps/mpi_cli_test.cpp
  apps/option_flags_test.cpp
  ../apps/map_output.cpp
  ../apps/option_flags.cpp
)
target_compile_options(voxmatch_tests PRIVATE ${VOXMATCH_WARNINGS})
target_compile_definitions(voxmatch_tests PRIVATE
  VOXMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VOXMATCH_BINARY="$<TARGET_FILE:voxmatch_cli>")
target_include_directories(voxmatch_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/apps)
target_include_directories(voxmatch_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(voxmatch_tests PRIVATE voxmatch::voxmatch GTest::gtest GTest::gmock
                      GTest::gtest_main CLI11::CLI11 Ceres::ceres opencv_core opencv_calib3d opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json octomap octomath
                      ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES})
add_dependencies(voxmatch_tests voxmatch_cli voxmatch_ssl_cli)
if(VOXMATCH_HAVE_MPI)
  # The MPI CLI tests run only against a voxmatch that can join an MPI job.
  target_compile_definitions(voxmatch_tests PRIVATE VOXMATCH_HAVE_MPI)
endif()

# Module ssl (libtorch) in its own executable, so that the other tests start without
# loading libtorch.
add_executable(voxmatch_ssl_tests
  test_util.cpp
  ssl/augment_test.cpp
  ssl/data_test.cpp
  ssl/linear_eval_test.cpp
  ssl/losses_test.cpp
  ssl/model_test.cpp
  ssl/train_test.cpp
)
target_compile_options(voxmatch_ssl_tests PRIVATE ${VOXMATCH_WARNINGS})
target_compile_definitions(voxmatch_ssl_tests PRIVATE
  VOXMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VOXMATCH_BINARY="$<TARGET_FILE:voxmatch_cli>")
target_include_directories(voxmatch_ssl_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxmatch_ssl_tests PRIVATE voxmatch::voxmatch voxmatch::ssl GTest::gtest
                      GTest::gmock GTest::gtest_main)
gtest_discover_tests(voxmatch_ssl_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fast)
# Two tiers: `ctest -L fast` (every test but the calibration solves, well under two minutes
# on two cores) and `ctest -L slow` (the Ceres calibration scenes); plain `ctest` runs both.
set(VOXMATCH_SLOW_TESTS
  "ExtrinsicRefiner.*:Cli.CalibratesASimulatedHomeAndChecksIt:Cli.KittiCalibration*:MpiCli.Calibrate*")
gtest_discover_tests(voxmatch_tests DISCOVERY_TIMEOUT 60 TEST_LIST voxmatch_fast_tests
                     TEST_FILTER "-${VOXMATCH_SLOW_TESTS}" PROPERTIES LABELS fast)
gtest_discover_tests(voxmatch_tests DISCOVERY_TIMEOUT 60 TEST_LIST voxmatch_slow_tests
                     TEST_FILTER "${VOXMATCH_SLOW_TESTS}" PROPERTIES LABELS slow)

# A downstream project builds against the installed package (find_package(voxmatch)).
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 600 LABELS fast)
