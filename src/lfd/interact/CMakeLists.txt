lfd_add_library(interact
  SOURCES leap_frame.cc leap_recording.cc leap_calibration.cc touch.cc hand_pose.cc synthetic_hands.cc
    hand_tracks.cc object_gestures.cc map_navigation.cc gesture_cases.cc leap_service.cc leap_replay_server.cc
    interactive_view.cc study_statistics.cc questionnaires.cc touch_study.cc touch_study_report.cc calibration_session.cc
  DEPS lfd_emulate lfd_scene lfd_display lfd_util opencv_calib3d opencv_imgproc Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)

lfd_add_test(interact interact_test
  SOURCES leap_frame_test.cc leap_calibration_test.cc touch_test.cc synthetic_hands_test.cc gestures_test.cc leap_service_test.cc touch_study_test.cc
  DEPS lfd_interact)
if(TARGET interact_test)  # (none with -DLFD_BUILD_TESTS=OFF)
  target_compile_definitions(interact_test PRIVATE LFD_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
endif()

# websocketpp 0.8.2 (Debian 12) does not compile as C++20 (template-ids on constructors and
# destructors); the two files that include it are C++17, behind interfaces that do not show it.
set_source_files_properties(leap_service.cc leap_replay_server.cc
    interactive_view.cc study_statistics.cc questionnaires.cc touch_study.cc touch_study_report.cc calibration_session.cc PROPERTIES COMPILE_OPTIONS "-std=c++17")
target_include_directories(lfd_interact PRIVATE ${WEBSOCKETPP_INCLUDE_DIR} ${ASIO_INCLUDE_DIR})
