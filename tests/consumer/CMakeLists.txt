# A project that uses an installed asperity, as a user's would (scripts/check-install).
cmake_minimum_required(VERSION 3.22)
project(asperity_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(asperity 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE asperity::asperity)
