lfd_add_library(calibrate
  SOURCES calibration_patterns.cc photo_simulation.cc display_calibration.cc
  DEPS lfd_display lfd_capture lfd_geometry lfd_util opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)

lfd_add_test(calibrate calibrate_test
  SOURCES display_calibration_test.cc
  DEPS lfd_calibrate)
