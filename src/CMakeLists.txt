# The asperity library, one static target per layer. A layer links only the layers below it
# (docs/design.md), and scripts/check-layers (a ctest test) fails on an include that points
# upwards:
#
#   core <- io <- render
#   core, io, roughness <- runs (batch, run record, process runner)
#   core <- roughness <- metrics, applications; metrics <- codec (compress --target's MSDM2)
#   metrics, applications, codec, runs <- experiments
#
# `asperity::asperity` is the whole library. Each folder of src/ is one layer; its public
# headers are include/asperity/<layer>/, its private ones sit beside its sources.
include(GNUInstallDirs)
# asperity_add_layer(LAYER SOURCES a.cpp b.cpp ... [LINKS deps...]): the sources of LAYER/ are
# listed (no glob: a file is built because it is named here; scripts/check-sources checks
# that every one is).
function(asperity_add_layer layer)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;LINKS")
  list(TRANSFORM arg_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/)
  add_library(asperity_${layer} STATIC ${arg_SOURCES})
  add_library(asperity::${layer} ALIAS asperity_${layer})
  target_include_directories(
    asperity_${layer} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(asperity_${layer} PROPERTIES EXPORT_NAME ${layer})
  set_property(GLOBAL APPEND PROPERTY ASPERITY_LAYERS asperity_${layer})
  target_link_libraries(asperity_${layer} PUBLIC ${arg_LINKS})
  asperity_set_warnings(asperity_${layer})
  # sqrt without the errno fallback call: same results, no branch in the window loops.
  target_compile_options(asperity_${layer} PRIVATE -fno-math-errno)
endfunction()

asperity_add_layer(
  core
  SOURCES
    adjacency.cpp
    huge_pages.cpp
    json.cpp
    mesh.cpp
    prepared_mesh.cpp
    stats.cpp
    threads.cpp
    timing.cpp
    toolkit.cpp
  LINKS Eigen3::Eigen)
target_compile_definitions(asperity_core PUBLIC ASPERITY_VERSION="${PROJECT_VERSION}")
if(ASPERITY_WITH_OPENMP)
  target_link_libraries(asperity_core PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(asperity_core PUBLIC ASPERITY_WITH_OPENMP=1)
endif()
# libpng writes the pictures of `asperity render` (io/image.h).
find_package(PNG REQUIRED)
asperity_add_layer(
  io
  SOURCES
    colormap.cpp
    image.cpp
    obj.cpp
    off.cpp
    output_files.cpp
    temporaries.cpp
    ply.cpp
    read_mesh.cpp
    stl.cpp
    vtk.cpp
    write.cpp
  LINKS asperity_core PNG::PNG)
# meshoptimizer: the simplifier of the proxy scale path (roughness/proxy.cpp), of the
# simplification experiment, and the rival codecs of the compression experiment.
find_package(meshoptimizer REQUIRED)
asperity_add_layer(
  roughness
  SOURCES
    classes.cpp
    curvature.cpp
    option_fields.cpp
    proxy.cpp
    roughness.cpp
    roughness_json.cpp
    shared_window.cpp
    smoothing.cpp
    window.cpp
  LINKS asperity_core)
target_link_libraries(asperity_roughness PRIVATE meshoptimizer::meshoptimizer)
# The shared window traversal's ball test has an AVX2 version behind runtime dispatch (a target
# attribute, no FMA); no contraction either, so both versions give the same bits.
# Kept out of unity builds (CMAKE_UNITY_BUILD), where its own options would not apply.
set_source_files_properties(roughness/shared_window.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off
                                                                   SKIP_UNITY_BUILD_INCLUSION ON)
asperity_add_layer(
  metrics
  SOURCES
    compare.cpp
    compare_fields.cpp
    compare_json.cpp
    compare_options.cpp
    distance.cpp
    estimators.cpp
    mepp_curvature.cpp
    msdm.cpp
    msdm2.cpp
  LINKS asperity_roughness)
asperity_add_layer(
  applications
  SOURCES
    application_fields.cpp
    attacks.cpp
    masking.cpp
    masking_json.cpp
    registration.cpp
    segmentation.cpp
    watermark.cpp
    watermark_embed.cpp
  LINKS asperity_roughness)
asperity_add_layer(
  codec
  SOURCES
    codec.cpp
    codec_fields.cpp
    codec_json.cpp
    codec_target.cpp
    connectivity.cpp
    geometry.cpp
  LINKS asperity_roughness asperity_metrics)
# FreeType draws the captions and colour-bar numbers of the pictures, in DejaVu Sans.
find_package(Freetype REQUIRED)
find_file(ASPERITY_FONT DejaVuSans.ttf PATHS /usr/share/fonts/truetype/dejavu REQUIRED
          NO_DEFAULT_PATH)
asperity_add_layer(
  render
  SOURCES
    render.cpp
    render_fields.cpp
    report.cpp
    text.cpp
  LINKS asperity_io Freetype::Freetype)
target_compile_definitions(asperity_render PRIVATE ASPERITY_FONT="${ASPERITY_FONT}")
# The report page (render/report.h): zlib compresses its payload, and its viewer script is
# web/src/viewer.js bundled with three.js from npm by esbuild (web/build.mjs) into a generated
# source. Without node and npm the library still builds, and `asperity report` says why it
# cannot write a page.
find_package(ZLIB REQUIRED)
target_link_libraries(asperity_render PRIVATE ZLIB::ZLIB)
find_program(ASPERITY_NODE node)
find_program(ASPERITY_NPM npm)
set(viewer_cpp ${CMAKE_CURRENT_BINARY_DIR}/report_viewer_script.cpp)
set(web ${PROJECT_SOURCE_DIR}/web)
set(ASPERITY_WEB_MODULES ${PROJECT_BINARY_DIR}/web/node_modules CACHE INTERNAL
    "node_modules of the report viewer (three.js, esbuild, and the browser test's drivers)")
if(ASPERITY_NODE AND ASPERITY_NPM)
  add_custom_command(
    OUTPUT ${viewer_cpp}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/web
    COMMAND ${CMAKE_COMMAND} -E copy ${web}/package.json ${web}/package-lock.json
            ${PROJECT_BINARY_DIR}/web/
    COMMAND ${ASPERITY_NPM} ci --prefix ${PROJECT_BINARY_DIR}/web --no-audit --no-fund
            --loglevel=error
    COMMAND ${ASPERITY_NODE} ${web}/build.mjs ${ASPERITY_WEB_MODULES} ${viewer_cpp}
    DEPENDS ${web}/package.json ${web}/package-lock.json ${web}/build.mjs ${web}/src/viewer.js
    COMMENT "Bundling the report viewer (web/src/viewer.js with three.js from npm)"
    VERBATIM)
else()
  message(WARNING "node or npm not found: `asperity report` will be unavailable "
                  "(scripts/install-deps installs them)")
  file(WRITE ${viewer_cpp}
       "#include <cstddef>\nnamespace asperity::detail {\n"
       "extern const char kReportViewerScript[];\nextern const std::size_t kReportViewerScriptSize;\n"
       "extern const char kReportViewerThreeVersion[];\n"
       "const char kReportViewerScript[] = \"\";\nconst std::size_t kReportViewerScriptSize = 0;\n"
       "const char kReportViewerThreeVersion[] = \"\";\n}\n")
endif()
target_sources(asperity_render PRIVATE ${viewer_cpp})
# The runs of the roughness maps: the batch engine (`asperity batch`, asperity.dask_batch),
# the run record every door prints, the names of the map outputs, the process runner, and
# the CLI's argument reader and command descriptions.
asperity_add_layer(
  runs
  SOURCES
    batch.cpp
    batch_options.cpp
    command_line.cpp
    command_text.cpp
    input_maps.cpp
    process.cpp
    roughness_maps.cpp
    run_record.cpp
  LINKS asperity_io asperity_roughness)
asperity_add_layer(
  experiments
  SOURCES
    charts.cpp
    compression.cpp
    estimators.cpp
    experiment_fields.cpp
    masking.cpp
    report.cpp
    simplification.cpp
    watermark.cpp
    watermark_benchmark.cpp
  LINKS asperity_io asperity_runs asperity_metrics asperity_applications asperity_codec
                   meshoptimizer::meshoptimizer)

# Exact tiles with halos and their files on disk (docs/algorithms.md, "Tiles").
asperity_add_layer(
  tiles
  SOURCES
    tile_fields.cpp
    tile_files.cpp
    tile_split.cpp
    tiles.cpp
  LINKS asperity_io asperity_roughness)

add_library(asperity INTERFACE)
add_library(asperity::asperity ALIAS asperity)
target_link_libraries(asperity INTERFACE asperity_io asperity_metrics asperity_applications
                                         asperity_codec asperity_render asperity_runs
                                         asperity_experiments asperity_tiles)

# Installation: headers, the layer archives and an exported CMake package, so that another
# project does find_package(asperity) and links asperity::asperity (tests/consumer/ is such
# a project; scripts/check-install builds it against an installed tree).
get_property(layers GLOBAL PROPERTY ASPERITY_LAYERS)
install(TARGETS ${layers} asperity EXPORT asperityTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/asperity
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT asperityTargets NAMESPACE asperity::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/asperity)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/asperityConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/asperityConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/asperity)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/asperityConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/asperityConfig.cmake
              ${PROJECT_BINARY_DIR}/asperityConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/asperity)
