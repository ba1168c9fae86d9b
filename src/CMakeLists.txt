# The asperity library, one static target per layer. A layer links only the layers below it
# (docs/design.md), and scripts/check-layers (a ctest test) fails on an include that points
# upwards:
#
#   core <- io <- render
#   core <- roughness <- metrics, applications, codec <- experiments
#
# `asperity::asperity` is the whole library. Each folder of src/ is one layer; its public
# headers are include/asperity/<layer>/, its private ones sit beside its sources.
include(GNUInstallDirs)
function(asperity_add_layer layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  add_library(asperity_${layer} STATIC ${sources})
  add_library(asperity::${layer} ALIAS asperity_${layer})
  target_include_directories(
    asperity_${layer} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(asperity_${layer} PROPERTIES EXPORT_NAME ${layer})
  set_property(GLOBAL APPEND PROPERTY ASPERITY_LAYERS asperity_${layer})
  target_link_libraries(asperity_${layer} PUBLIC ${ARGN})
  asperity_set_warnings(asperity_${layer})
  # sqrt without the errno fallback call: same results, no branch in the window loops.
  target_compile_options(asperity_${layer} PRIVATE -fno-math-errno)
endfunction()

asperity_add_layer(core Eigen3::Eigen)
target_compile_definitions(asperity_core PUBLIC ASPERITY_VERSION="${PROJECT_VERSION}")
if(ASPERITY_WITH_OPENMP)
  target_link_libraries(asperity_core PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(asperity_core PUBLIC ASPERITY_WITH_OPENMP=1)
endif()
# libpng writes the pictures of `asperity render` (io/image.h).
find_package(PNG REQUIRED)
asperity_add_layer(io asperity_core PNG::PNG)
asperity_add_layer(roughness asperity_core)
asperity_add_layer(metrics asperity_roughness)
asperity_add_layer(applications asperity_roughness)
asperity_add_layer(codec asperity_roughness)
# FreeType draws the captions and colour-bar numbers of the pictures, in DejaVu Sans.
find_package(Freetype REQUIRED)
find_file(ASPERITY_FONT DejaVuSans.ttf PATHS /usr/share/fonts/truetype/dejavu REQUIRED
          NO_DEFAULT_PATH)
asperity_add_layer(render asperity_io Freetype::Freetype)
target_compile_definitions(asperity_render PRIVATE ASPERITY_FONT="${ASPERITY_FONT}")
# meshoptimizer: the simplifier of the simplification experiment and the rival codecs of the
# compression experiment.
find_package(meshoptimizer REQUIRED)
asperity_add_layer(experiments asperity_io asperity_metrics asperity_applications asperity_codec
                   meshoptimizer::meshoptimizer)

add_library(asperity INTERFACE)
add_library(asperity::asperity ALIAS asperity)
target_link_libraries(asperity INTERFACE asperity_io asperity_metrics asperity_applications
                                         asperity_codec asperity_render asperity_experiments)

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
