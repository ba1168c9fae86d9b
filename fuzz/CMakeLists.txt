# The fuzzers of `make fuzz` (configure with clang and -DASPERITY_FUZZ=ON): the mesh decoder
# (.asp streams) and the mesh readers (OFF, PLY, OBJ, STL).
foreach(target decode read)
  add_executable(asperity_${target}_fuzzer ${target}_fuzzer.cpp)
  target_link_libraries(asperity_${target}_fuzzer PRIVATE asperity)
  target_compile_options(asperity_${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(asperity_${target}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()
