lfd_add_library(interact
  SOURCES leap_frame.cc leap_recording.cc leap_calibration.cc touch.cc hand_pose.cc synthetic_hands.cc
    hand_tracks.cc object_gestures.cc map_navigation.cc gesture_cases.cc
  DEPS lfd_display lfd_util opencv_calib3d Eigen3::Eigen nlohmann_json::nlohmann_json)

lfd_add_test(interact interact_test
  SOURCES leap_frame_test.cc leap_calibration_test.cc touch_test.cc synthetic_hands_test.cc gestures_test.cc
  DEPS lfd_interact)
target_compile_definitions(interact_test PRIVATE LFD_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
