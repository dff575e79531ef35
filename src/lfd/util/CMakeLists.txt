lfd_add_library(util
  SOURCES check.cc embedded_preset.cc file_io.cc image_grid.cc image_io.cc json.cc log.cc parallel.cc progress.cc timer.cc
  DEPS fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json TBB::tbb opencv_core opencv_imgcodecs)

lfd_add_test(util util_test
  SOURCES json_test.cc parallel_test.cc progress_test.cc file_io_test.cc check_test.cc image_grid_test.cc
  DEPS lfd_util)
