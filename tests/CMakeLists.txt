# End-to-end tests over the `lfd` command line.
foreach(t cli_test cli_output_test cli_retarget_test cli_cluster_test cli_interact_test cli_gl_test cli_serve_test)
  lfd_add_test(cli ${t} SOURCES ${t}.cc DEPS lfd_util nlohmann_json::nlohmann_json opencv_videoio opencv_imgcodecs)
  target_compile_definitions(${t} PRIVATE LFD_BINARY="$<TARGET_FILE:lfd>" LFD_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR})
  add_dependencies(${t} lfd)
endforeach()

# The fuzz targets' seeds and every input fuzzing found, replayed through the loaders.
lfd_add_test(fuzz fuzz_regression_test SOURCES fuzz_regression_test.cc DEPS lfd_fuzz_inputs)

# docs/architecture.md's layer order holds.
lfd_add_test(architecture layering_test SOURCES layering_test.cc DEPS lfd_util)

# The serve test talks HTTP to the server it starts.
target_link_libraries(cli_serve_test PRIVATE PkgConfig::HTTPLIB Threads::Threads)

# The interaction tests write synthetic Leap recordings for the commands to play.
target_link_libraries(cli_interact_test PRIVATE lfd_interact)

# glxgears through the wrapper for real: an X server of its own.
find_package(X11 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS GLX OpenGL)
# Our own GL programs: no sanitizers (their GL calls reach an uninstrumented interposer).
foreach(app gl_hint_app gl_checker_app gl_core_model_app)
  add_executable(${app} ${app}.cc)
  target_include_directories(${app} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(${app} PRIVATE OpenGL::GL X11::X11)
  if(LFD_SANITIZE OR LFD_FUZZ)
    target_compile_options(${app} PRIVATE -fno-sanitize=all -fno-sanitize-coverage=trace-pc-guard,trace-cmp)
    target_link_options(${app} PRIVATE -fno-sanitize=all)
  endif()
endforeach()
target_link_libraries(gl_core_model_app PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
target_compile_definitions(cli_gl_test PRIVATE GL_HINT_APP="$<TARGET_FILE:gl_hint_app>" GL_CHECKER_APP="$<TARGET_FILE:gl_checker_app>"
                                               GL_CORE_MODEL_APP="$<TARGET_FILE:gl_core_model_app>")
add_dependencies(cli_gl_test lfd_glwrap gl_hint_app gl_checker_app gl_core_model_app)
target_link_libraries(cli_gl_test PRIVATE lfd_cluster lfd_gl)
add_test(NAME gl/GlxgearsUnderXvfb
         COMMAND xvfb-run -a -s "-screen 0 640x480x24" $<TARGET_FILE:cli_gl_test> "--gtest_filter=Cli.GlRun*:Cli.TheWrapper*:Cli.GlHints*:Cli.GlBackEnd*:Cli.GlNode*:Cli.GlCore*")
set_tests_properties(gl/GlxgearsUnderXvfb PROPERTIES TIMEOUT 400 FAIL_REGULAR_EXPRESSION "SKIPPED|FAILED")

# The viewer in a real browser (docs/api.md): playwright-core (tests/browser, installed by
# scripts/install-deps.sh) driving Debian's Chromium headless against `lfd serve`; screenshots
# in build/browser/.
add_test(NAME browser/ViewerPlaywright
         COMMAND node ${CMAKE_SOURCE_DIR}/tests/browser/viewer_test.mjs $<TARGET_FILE:lfd> ${CMAKE_BINARY_DIR}/browser)
set_tests_properties(browser/ViewerPlaywright PROPERTIES TIMEOUT 300)
