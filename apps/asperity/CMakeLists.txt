file(GLOB ASPERITY_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(asperity_cli ${ASPERITY_CLI_SOURCES})
set_target_properties(asperity_cli PROPERTIES OUTPUT_NAME asperity)
# meshoptimizer's simplifier drives `asperity experiment simplification`.
find_package(meshoptimizer REQUIRED)
target_link_libraries(asperity_cli PRIVATE asperity meshoptimizer::meshoptimizer)
asperity_set_warnings(asperity_cli)
