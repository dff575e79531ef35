lfd_add_library(transmit
  SOURCES usage_masks.cc frame_packing.cc
  DEPS lfd_lightfield lfd_display lfd_capture lfd_util opencv_core opencv_imgproc)

lfd_add_test(transmit transmit_test
  SOURCES usage_masks_test.cc frame_packing_test.cc
  DEPS lfd_transmit lfd_scene)
