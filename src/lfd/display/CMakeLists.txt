file(GLOB LFD_DISPLAY_PRESET_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/presets/displays/*.json)
lfd_embed_presets(${CMAKE_BINARY_DIR}/src/lfd/display/presets_data.h kDisplayPresets
  ${LFD_DISPLAY_PRESET_FILES})

lfd_add_library(display
  SOURCES cubic_warp.cc module_projection.cc display.cc display_geometry.cc display_json.cc
          display_summary.cc display_plot.cc placement.cc depth_retarget.cc display_perturbation.cc
  DEPS lfd_geometry lfd_util opencv_core opencv_imgproc opencv_imgcodecs)

lfd_add_test(display display_test
  SOURCES display_geometry_test.cc display_json_test.cc display_presets_test.cc
          cubic_warp_test.cc display_plot_test.cc depth_retarget_test.cc display_perturbation_test.cc
  DEPS lfd_display)
