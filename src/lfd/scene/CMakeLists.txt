find_package(embree 3 REQUIRED)
find_package(tinyobjloader REQUIRED)

lfd_add_library(scene
  SOURCES scene.cc mesh_builders.cc procedural_textures.cc builtin_scenes.cc model_loading.cc
          scene_json.cc placement.cc ray_tracer.cc renderers.cc render_outputs.cc
  DEPS lfd_display lfd_capture lfd_geometry lfd_util embree tinyobjloader::tinyobjloader
       opencv_core opencv_imgproc opencv_imgcodecs)

lfd_add_test(scene scene_test
  SOURCES ray_tracer_test.cc scene_loading_test.cc render_outputs_test.cc
  DEPS lfd_scene)
