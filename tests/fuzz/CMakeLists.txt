# libFuzzer targets for every parser of outside input (scripts/fuzz.sh builds and runs them):
# clang, -DGRASPVS_FUZZ=ON, which builds graspvs_core alone, instrumented.
foreach(target rectangles labels scene_yaml config splits image checkpoint_meta png)
  add_executable(fuzz_${target} fuzz_${target}.cc)
  target_link_libraries(fuzz_${target} PRIVATE graspvs_core)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_png PRIVATE ZLIB::ZLIB)  # it fixes each chunk's CRC-32
