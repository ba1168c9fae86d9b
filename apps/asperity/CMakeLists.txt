add_executable(
  asperity_cli
  cli.cpp
  codec_commands.cpp
  commands.cpp
  experiments.cpp
  main.cpp
  render_command.cpp
  tile_command.cpp
  watermark_commands.cpp)
set_target_properties(asperity_cli PROPERTIES OUTPUT_NAME asperity)
target_link_libraries(asperity_cli PRIVATE asperity)
asperity_set_warnings(asperity_cli)
include(GNUInstallDirs)
install(TARGETS asperity_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
