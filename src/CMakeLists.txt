# The asperity library: one source per public header, private helpers in detail/ and io/.
file(GLOB ASPERITY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/codec/*.cpp)
add_library(asperity STATIC ${ASPERITY_SOURCES})
target_include_directories(asperity PUBLIC ${PROJECT_SOURCE_DIR}/include
                                    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(asperity PUBLIC Eigen3::Eigen)
target_compile_definitions(asperity PUBLIC ASPERITY_VERSION="${PROJECT_VERSION}")
if(ASPERITY_WITH_OPENMP)
  target_link_libraries(asperity PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(asperity PUBLIC ASPERITY_WITH_OPENMP=1)
endif()
asperity_set_warnings(asperity)
# sqrt without the errno fallback call: same results, no branch in the window loops.
target_compile_options(asperity PRIVATE -fno-math-errno)
