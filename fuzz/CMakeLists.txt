# The decoder fuzzer: configure with clang and -DASPERITY_FUZZ=ON (see `make fuzz`).
add_executable(asperity_decode_fuzzer decode_fuzzer.cpp)
target_link_libraries(asperity_decode_fuzzer PRIVATE asperity)
target_compile_options(asperity_decode_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(asperity_decode_fuzzer PRIVATE -fsanitize=fuzzer)
