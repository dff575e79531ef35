find_package(OpenCV 4.6 REQUIRED COMPONENTS imgproc videoio)

lfd_add_library(lightfield
  SOURCES capture_frames.cc conversion_table.cc plain_converter.cc census.cc sweep_kernels.cc depth_sweep.cc all_in_focus.cc scene_depth_range.cc stereo_metrics.cc camera_depth.cc
  DEPS lfd_display lfd_capture lfd_util opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)

# The kernels' portable, AVX2 and AVX-512 paths give the same bits only if no path fuses a
# multiply and an add (AVX-512 has FMA, and -march=native would give the portable path one).
set_source_files_properties(sweep_kernels.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

lfd_add_test(lightfield lightfield_test
  SOURCES conversion_test.cc capture_frames_test.cc all_in_focus_test.cc sweep_kernels_test.cc stereo_metrics_test.cc
  DEPS lfd_lightfield lfd_scene lfd_emulate)
# Real external data (../shared/data, docs/all-in-focus.md); LFD_SHARED_DATA overrides it.
if(TARGET lightfield_test)  # (none with -DLFD_BUILD_TESTS=OFF)
  target_compile_definitions(lightfield_test PRIVATE LFD_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
endif()
