find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
lfd_add_library(gl
  SOURCES gl_stream.cc gl_stream_writer.cc gl_core_state.cc gl_formats.cc gl_replay.cc shader_draws.cc module_renderer.cc reference_render.cc
  DEPS lfd_scene lfd_display lfd_util Eigen3::Eigen opencv_core OpenGL::OpenGL OpenGL::EGL)

# The interposer preloaded into OpenGL programs: the standard library and libdl only, symbols
# hidden but the GL/GLX entry points it wraps; built beside the lfd binary, where `lfd gl run`
# looks for it.
add_library(lfd_glwrap SHARED glwrap.cc glwrap_core.cc gl_stream_writer.cc gl_formats.cc)
target_include_directories(lfd_glwrap PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_options(lfd_glwrap PRIVATE -fvisibility=hidden -fvisibility-inlines-hidden)
target_link_libraries(lfd_glwrap PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
set_target_properties(lfd_glwrap PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} OUTPUT_NAME lfd_glwrap)

lfd_add_test(gl gl_test
  SOURCES gl_stream_test.cc gl_core_state_test.cc
  DEPS lfd_gl)

# A preloaded library cannot carry the sanitizers' runtimes into a program built without them.
if(LFD_SANITIZE OR LFD_FUZZ)
  target_compile_options(lfd_glwrap PRIVATE -fno-sanitize=all -fno-sanitize-coverage=trace-pc-guard,trace-cmp)
  target_link_options(lfd_glwrap PRIVATE -fno-sanitize=all)
endif()
