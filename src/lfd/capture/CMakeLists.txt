file(GLOB LFD_RIG_PRESET_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/presets/rigs/*.json)
lfd_embed_presets(${CMAKE_BINARY_DIR}/src/lfd/capture/presets_data.h kRigPresets
  ${LFD_RIG_PRESET_FILES})

lfd_add_library(capture
  SOURCES camera.cc rig.cc rig_json.cc calibration_import.cc
  DEPS lfd_geometry lfd_util opencv_core opencv_calib3d)

lfd_add_test(capture capture_test
  SOURCES camera_test.cc rig_test.cc calibration_import_test.cc
  DEPS lfd_capture)
