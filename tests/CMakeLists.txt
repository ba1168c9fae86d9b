# One GoogleTest binary, one <module>_test.cpp per module; procedural shapes in shapes.cpp.
find_package(GTest REQUIRED)
find_package(ZLIB REQUIRED)  # report_test decodes the pages
include(GoogleTest)
# Every test source, named (scripts/check-sources fails on one that is not).
add_executable(
  asperity_tests
  analytic_test.cpp
  batch_test.cpp
  cli_defaults_test.cpp
  cli_test.cpp
  codec_cli_test.cpp
  codec_connectivity_test.cpp
  codec_geometry_test.cpp
  codec_golden_test.cpp
  codec_test.cpp
  compare_test.cpp
  compress_target_test.cpp
  curvature_test.cpp
  distance_test.cpp
  estimators_test.cpp
  experiment_test.cpp
  hostile_input_test.cpp
  huge_pages_test.cpp
  io_test.cpp
  masking_test.cpp
  mesh_test.cpp
  metric_test.cpp
  msdm2_test.cpp
  option_fields_test.cpp
  prepared_mesh_test.cpp
  proxy_test.cpp
  reference_test.cpp
  render_test.cpp
  report_test.cpp
  reuse_test.cpp
  roughness_test.cpp
  shapes.cpp
  shared_window_test.cpp
  smoothing_test.cpp
  stability_test.cpp
  threads_test.cpp
  tiles_test.cpp
  toolkit_test.cpp
  watermark_benchmark_test.cpp
  watermark_test.cpp
  window_test.cpp)
target_link_libraries(asperity_tests PRIVATE asperity GTest::gtest GTest::gtest_main ZLIB::ZLIB)
target_include_directories(asperity_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                  ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(
  asperity_tests PRIVATE ASPERITY_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                         ASPERITY_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
                         ASPERITY_CLI="$<TARGET_FILE:asperity_cli>")
asperity_set_warnings(asperity_tests)
# In a unity build (the ci preset) four test files per unit, so that both cores stay busy to
# the end.
set_target_properties(asperity_tests PROPERTIES UNITY_BUILD_BATCH_SIZE 4)
gtest_discover_tests(asperity_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
# The layering rule of docs/design.md: no include points to a layer above its own.
add_test(NAME Layers.NoUpwardInclude COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-layers)
# Every source named in its CMakeLists.txt, no glob, no tab in the sources.
add_test(NAME Sources.ListedAndClean COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-sources)
# The report page in a real browser: headless Chromium (software WebGL) opens the page from
# disk, driven by playwright-core from the viewer's node_modules (web/test/report_test.mjs).
# Skipped (exit 77) without Chromium, except under CI=true where that is a failure.
if(ASPERITY_NODE AND ASPERITY_NPM)
  add_test(NAME Report.OpensInChromium
           COMMAND ${ASPERITY_NODE} ${PROJECT_SOURCE_DIR}/web/test/report_test.mjs
                   $<TARGET_FILE:asperity_cli> ${CMAKE_CURRENT_BINARY_DIR}/report-browser)
  set_tests_properties(Report.OpensInChromium PROPERTIES
    ENVIRONMENT "ASPERITY_WEB_MODULES=${ASPERITY_WEB_MODULES}" SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
