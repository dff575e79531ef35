find_package(ZLIB REQUIRED)

lfd_add_library(cluster
  SOURCES frame_message.cc
  DEPS lfd_retarget lfd_transmit lfd_lightfield lfd_display lfd_util ZLIB::ZLIB)

lfd_add_test(cluster cluster_test
  SOURCES frame_message_test.cc
  DEPS lfd_cluster)
