find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavutil libswscale)

lfd_add_library(transmit
  SOURCES usage_masks.cc frame_packing.cc video_coding.cc h264_stream.cc capture_coding.cc coding_quality.cc rate_distortion.cc
  DEPS lfd_lightfield lfd_display lfd_capture lfd_util opencv_core opencv_imgproc opencv_imgcodecs PkgConfig::FFMPEG)

lfd_add_test(transmit transmit_test
  SOURCES usage_masks_test.cc frame_packing_test.cc video_coding_test.cc h264_stream_test.cc coding_quality_test.cc
  DEPS lfd_transmit lfd_scene)
