find_package(ZLIB REQUIRED)
find_package(cppzmq REQUIRED)
find_package(glfw3 REQUIRED)
find_package(OpenGL REQUIRED)
# A frame's PNG and JPEG parts are decoded by libpng and libjpeg themselves (frame_codec.cc).
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)

lfd_add_library(cluster
  SOURCES frame_message.cc frame_transport.cc frame_codec.cc stream_coding.cc frame_source.cc swap_barrier.cc shm_ring.cc presenter.cc window_presenter.cc render_node.cc live_run.cc control_channel.cc zmq_context.cc
  DEPS lfd_retarget lfd_transmit lfd_lightfield lfd_display lfd_util ZLIB::ZLIB PNG::PNG JPEG::JPEG cppzmq opencv_imgcodecs opencv_videoio rt glfw OpenGL::GL)

lfd_add_test(cluster cluster_test
  SOURCES frame_message_test.cc frame_transport_test.cc frame_codec_test.cc stream_coding_test.cc frame_source_test.cc swap_barrier_test.cc shm_ring_test.cc window_presenter_test.cc render_node_test.cc control_channel_test.cc
  DEPS lfd_cluster)

# norm:// multicast for real: the same binary's norm tests inside a network namespace.
if(LFD_BUILD_TESTS)
  add_test(NAME cluster/NormMulticastInANetworkNamespace
           COMMAND ${CMAKE_SOURCE_DIR}/tests/netns_multicast.sh $<TARGET_FILE:cluster_test> "FrameTransportNorm.*")
  set_tests_properties(cluster/NormMulticastInANetworkNamespace PROPERTIES TIMEOUT 180)
  # The node's window for real: an X server of its own (Xvfb), the window read back.
  add_test(NAME cluster/WindowUnderXvfb
           COMMAND xvfb-run -a -s "-screen 0 1280x720x24" $<TARGET_FILE:cluster_test> "--gtest_filter=WindowPresenter.TheWindow*")
  set_tests_properties(cluster/WindowUnderXvfb PROPERTIES TIMEOUT 120 FAIL_REGULAR_EXPRESSION "SKIPPED|FAILED")
endif()
