# One libFuzzer target per input format (DESIGN.md "Reliability rules"). lfd_fuzz_inputs, what
# each target feeds, is built in every configuration: the regression test replays
# tests/corpus/ and the seed corpora through it. The targets themselves need clang
# (-DLFD_FUZZ=ON; `make fuzz`).
lfd_add_library(fuzz_inputs
  SOURCES fuzz_inputs.cc
  DEPS lfd_calibrate lfd_gl lfd_interact lfd_cluster lfd_retarget lfd_transmit lfd_lightfield lfd_scene lfd_capture lfd_display lfd_serve_parameters lfd_util opencv_imgcodecs)
target_include_directories(lfd_fuzz_inputs PUBLIC ${CMAKE_SOURCE_DIR})

set(LFD_FUZZ_TARGETS display_json rig_json opencv_calibration colmap_text scene_json capture_json layout_json conversion_table pfm_image obj_mtl gltf all_in_focus_options retarget_options retarget_json frame_message stream_message leap_frame interact_json gl_stream calibration_photos output_marker request_parameters)
if(LFD_FUZZ)
  foreach(t ${LFD_FUZZ_TARGETS})
    add_executable(${t}_fuzz ${t}_fuzz.cc)
    target_link_libraries(${t}_fuzz PRIVATE lfd_fuzz_inputs)
    target_link_options(${t}_fuzz PRIVATE -fsanitize=fuzzer)
    list(APPEND fuzz_executables ${t}_fuzz)
  endforeach()
  add_custom_target(fuzz_targets DEPENDS ${fuzz_executables})
endif()
