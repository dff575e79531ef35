lfd_add_library(retarget
  SOURCES spring_solver.cc saliency.cc retarget_function.cc retarget_plots.cc capture_retarget.cc
  DEPS lfd_lightfield lfd_display lfd_util opencv_core opencv_imgproc)

lfd_add_test(retarget retarget_test
  SOURCES spring_solver_test.cc retarget_function_test.cc capture_retarget_test.cc
  DEPS lfd_retarget lfd_scene)
