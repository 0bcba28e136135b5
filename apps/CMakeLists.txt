add_executable(voxmatch_cli main.cpp info.cpp import_kitti.cpp simulate.cpp mine.cpp evaluate.cpp calibrate.cpp compare.cpp crops.cpp map_output.cpp option_flags.cpp plot.cpp run_app.cpp scale_out.cpp scoring.cpp)
set_target_properties(voxmatch_cli PROPERTIES OUTPUT_NAME voxmatch
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_options(voxmatch_cli PRIVATE ${VOXMATCH_WARNINGS})
target_link_libraries(voxmatch_cli PRIVATE voxmatch::voxmatch CLI11::CLI11
                      nlohmann_json::nlohmann_json yaml-cpp
                      octomap octomath glog::glog opencv_core opencv_imgproc opencv_imgcodecs
                      ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES})
target_include_directories(voxmatch_cli SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# The learning subcommands, on libtorch; voxmatch hands `train` and `linear-eval` to it.
add_executable(voxmatch_ssl_cli ssl_main.cpp train.cpp linear_eval.cpp run_app.cpp)
set_target_properties(voxmatch_ssl_cli PROPERTIES OUTPUT_NAME voxmatch-ssl
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_options(voxmatch_ssl_cli PRIVATE ${VOXMATCH_WARNINGS})
target_link_libraries(voxmatch_ssl_cli PRIVATE voxmatch::ssl voxmatch::dist CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(voxmatch_cli voxmatch_ssl_cli)
install(TARGETS voxmatch_cli voxmatch_ssl_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
