# End-to-end tests over the `lfd` command line.
lfd_add_test(cli cli_test SOURCES cli_test.cc DEPS lfd_util nlohmann_json::nlohmann_json opencv_videoio opencv_imgcodecs)
target_compile_definitions(cli_test PRIVATE LFD_BINARY="$<TARGET_FILE:lfd>")
add_dependencies(cli_test lfd)
