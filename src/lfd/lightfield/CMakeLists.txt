lfd_add_library(lightfield
  SOURCES capture_frames.cc conversion_table.cc plain_converter.cc
  DEPS lfd_scene lfd_display lfd_capture lfd_util opencv_core)

lfd_add_test(lightfield lightfield_test
  SOURCES conversion_test.cc
  DEPS lfd_lightfield lfd_scene lfd_emulate)
