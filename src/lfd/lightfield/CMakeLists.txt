find_package(OpenCV 4.6 REQUIRED COMPONENTS videoio)

lfd_add_library(lightfield
  SOURCES capture_frames.cc conversion_table.cc plain_converter.cc
  DEPS lfd_display lfd_capture lfd_util opencv_core opencv_imgcodecs opencv_videoio)

lfd_add_test(lightfield lightfield_test
  SOURCES conversion_test.cc capture_frames_test.cc
  DEPS lfd_lightfield lfd_scene lfd_emulate)
