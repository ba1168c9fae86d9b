# Benchmarks: never run by ctest. `make bench` runs bench/run_benchmarks.sh, which times
# roughness on the real meshes of ../shared/data/meshes (when present).
foreach(tool subdivide roughness)
  add_executable(asperity_bench_${tool} ${tool}.cpp)
  target_link_libraries(asperity_bench_${tool} PRIVATE asperity)
  asperity_set_warnings(asperity_bench_${tool})
endforeach()
