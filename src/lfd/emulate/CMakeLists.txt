find_package(OpenCV 4.6 REQUIRED COMPONENTS quality videoio)

lfd_add_library(emulate
  SOURCES module_images.cc emulator.cc seen_modules.cc observer_eyes.cc blur_model.cc metrics.cc video_writer.cc
          conversion_quality.cc retarget_quality.cc scene_retarget.cc
  DEPS lfd_retarget lfd_lightfield lfd_scene lfd_display lfd_util opencv_core opencv_imgproc opencv_quality opencv_videoio)

lfd_add_test(emulate emulate_test
  SOURCES emulator_test.cc metrics_test.cc conversion_quality_test.cc
  DEPS lfd_emulate lfd_scene)
