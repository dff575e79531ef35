lfd_add_library(geometry
  SOURCES piecewise_linear.cc rigid3.cc transform_json.cc
  DEPS lfd_util Eigen3::Eigen)

lfd_add_test(geometry geometry_test SOURCES geometry_test.cc DEPS lfd_geometry)
