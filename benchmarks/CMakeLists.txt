add_executable(voxmatch_benchmarks calib_benchmark.cpp core_benchmark.cpp io_benchmark.cpp
                                  mining_benchmark.cpp sim_benchmark.cpp)
# Training throughput, on libtorch, in its own executable (as the ssl tests are).
add_executable(voxmatch_ssl_benchmarks ssl_benchmark.cpp)
target_compile_options(voxmatch_ssl_benchmarks PRIVATE ${VOXMATCH_WARNINGS})
target_link_libraries(voxmatch_ssl_benchmarks PRIVATE voxmatch::ssl benchmark::benchmark
                      benchmark::benchmark_main)
target_compile_options(voxmatch_benchmarks PRIVATE ${VOXMATCH_WARNINGS})
target_compile_definitions(voxmatch_benchmarks PRIVATE VOXMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(voxmatch_benchmarks PRIVATE voxmatch::voxmatch benchmark::benchmark
                      benchmark::benchmark_main)
