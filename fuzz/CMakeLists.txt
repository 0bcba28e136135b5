# One libFuzzer executable per reader (fuzz/reader_fuzz.cpp), seeded from fuzz/corpus/READER/.
# Configured with -DVOXMATCH_FUZZ=ON and clang; scripts/fuzz.sh builds and runs them.
set(VOXMATCH_FUZZ_READERS
    camera_yaml trajectory kitti_poses kitti_labels kitti_calibration objects_csv frames_csv
    detections_csv coco_json mine_config study_file)
add_custom_target(voxmatch_fuzzers)
foreach(reader IN LISTS VOXMATCH_FUZZ_READERS)
  add_executable(fuzz_${reader} reader_fuzz.cpp)
  target_compile_definitions(fuzz_${reader} PRIVATE VOXMATCH_FUZZ_READER="${reader}")
  target_compile_options(fuzz_${reader} PRIVATE ${VOXMATCH_WARNINGS})
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${reader} PRIVATE voxmatch_io voxmatch_mining voxmatch_eval)
  set_target_properties(fuzz_${reader} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(voxmatch_fuzzers fuzz_${reader})
endforeach()
