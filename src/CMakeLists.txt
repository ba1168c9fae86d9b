# The asperity library, one static target per layer. A layer links only the layers below it
# (docs/design.md), and scripts/check-layers (a ctest test) fails on an include that points
# upwards:
#
#   core <- io
#   core <- roughness <- metrics, applications, codec <- experiments
#
# `asperity::asperity` is the whole library. Each folder of src/ is one layer; its public
# headers are include/asperity/<layer>/, its private ones sit beside its sources.
function(asperity_add_layer layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  add_library(asperity_${layer} STATIC ${sources})
  add_library(asperity::${layer} ALIAS asperity_${layer})
  target_include_directories(asperity_${layer} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                               PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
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
asperity_add_layer(io asperity_core)
asperity_add_layer(roughness asperity_core)
asperity_add_layer(metrics asperity_roughness)
asperity_add_layer(applications asperity_roughness)
asperity_add_layer(codec asperity_roughness)

add_library(asperity INTERFACE)
add_library(asperity::asperity ALIAS asperity)
target_link_libraries(asperity INTERFACE asperity_io asperity_metrics asperity_applications
                                         asperity_codec)
