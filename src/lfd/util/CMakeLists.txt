lfd_add_library(util
  SOURCES check.cc depth_picture.cc embedded_preset.cc file_io.cc image_grid.cc image_io.cc json.cc log.cc output_files.cc parallel.cc path_names.cc progress.cc psnr.cc timer.cc version.cc
  DEPS fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json TBB::tbb opencv_core opencv_imgproc opencv_imgcodecs)
set_source_files_properties(version.cc PROPERTIES COMPILE_DEFINITIONS LFD_VERSION_STRING="${PROJECT_VERSION}")

lfd_add_test(util util_test
  SOURCES json_test.cc parallel_test.cc progress_test.cc file_io_test.cc check_test.cc testing_test.cc image_grid_test.cc path_names_test.cc image_io_test.cc output_files_test.cc
  DEPS lfd_util)
