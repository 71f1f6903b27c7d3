# The `org` command: one file per subcommand group (apps/<group>_commands.cc).
file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(org ${app_sources})
target_link_libraries(org PRIVATE org_core org_dataset org_capture org_sim org_detect org_eval org_calib org_annotate org_rosbag CLI11::CLI11)
install(TARGETS org RUNTIME DESTINATION bin)
