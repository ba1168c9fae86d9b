# Benchmarks: never run by ctest. `make bench` runs bench/run_benchmarks.sh.
find_package(benchmark REQUIRED)
add_executable(asperity_bench_subdivide subdivide.cpp)
target_link_libraries(asperity_bench_subdivide PRIVATE asperity)
asperity_set_warnings(asperity_bench_subdivide)
