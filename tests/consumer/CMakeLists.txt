# A tiny downstream project: finds the installed voxmatch package and links voxmatch::voxmatch.
cmake_minimum_required(VERSION 3.22)
project(voxmatch_consumer LANGUAGES C CXX)
find_package(voxmatch 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE voxmatch::voxmatch)
