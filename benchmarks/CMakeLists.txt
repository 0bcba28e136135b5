add_executable(voxmatch_benchmarks calib_benchmark.cpp core_benchmark.cpp io_benchmark.cpp
                                  mining_benchmark.cpp sim_benchmark.cpp)
target_compile_options(voxmatch_benchmarks PRIVATE ${VOXMATCH_WARNINGS})
target_compile_definitions(voxmatch_benchmarks PRIVATE VOXMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(voxmatch_benchmarks PRIVATE voxmatch::voxmatch benchmark::benchmark
                      benchmark::benchmark_main)
