# One GoogleTest binary, one <module>_test.cpp per module; procedural shapes in shapes.cpp.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB ASPERITY_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(asperity_tests ${ASPERITY_TEST_SOURCES})
target_link_libraries(asperity_tests PRIVATE asperity GTest::gtest GTest::gtest_main)
target_include_directories(asperity_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                  ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(
  asperity_tests PRIVATE ASPERITY_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                         ASPERITY_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
                         ASPERITY_CLI="$<TARGET_FILE:asperity_cli>")
asperity_set_warnings(asperity_tests)
gtest_discover_tests(asperity_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
# The layering rule of docs/design.md: no include points to a layer above its own.
add_test(NAME Layers.NoUpwardInclude COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-layers)
