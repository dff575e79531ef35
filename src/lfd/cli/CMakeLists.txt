lfd_add_library(cli
  SOURCES run.cc interrupts.cc output_checks.cc display_command.cc rig_command.cc scene_command.cc emulate_command.cc convert_command.cc reduce_command.cc reduce_encode_command.cc reduce_pack_command.cc reduce_rd_study_command.cc quality_command.cc study_command.cc demo_command.cc demo_report.cc retarget_setup.cc retarget_command.cc retarget_study_command.cc cluster_command.cc interact_command.cc interact_live_command.cc interact_play_command.cc interact_study_command.cc gl_command.cc gl_live_command.cc gl_program.cc calibrate_command.cc serve_command.cc
  DEPS lfd_serve lfd_calibrate lfd_gl lfd_interact lfd_cluster lfd_retarget lfd_transmit lfd_lightfield opencv_calib3d lfd_emulate lfd_scene lfd_display lfd_capture lfd_util CLI11::CLI11)

lfd_light_optimisation(lfd_cli)

add_executable(lfd main.cc)
target_link_libraries(lfd PRIVATE lfd_cli)
set_target_properties(lfd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
