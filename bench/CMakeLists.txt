# Google Benchmark targets; run with `make bench` (figures in docs/performance.md).
function(lfd_add_benchmark name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

lfd_add_benchmark(display_geometry_bench lfd_display lfd_capture)
lfd_add_benchmark(scene_render_bench lfd_scene)
lfd_add_benchmark(emulator_bench lfd_emulate lfd_scene)
lfd_add_benchmark(conversion_bench lfd_lightfield lfd_scene)
lfd_add_benchmark(all_in_focus_bench lfd_lightfield lfd_scene opencv_calib3d)
lfd_add_benchmark(retarget_bench lfd_retarget lfd_scene)
