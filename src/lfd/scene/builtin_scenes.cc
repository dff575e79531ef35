#include "lfd/scene/builtin_scenes.h"

#include <cmath>

#include "lfd/scene/mesh_builders.h"
#include "lfd/scene/procedural_textures.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

using V3 = Eigen::Vector3d;
using C3 = Eigen::Vector3f;

int AddTexture(Scene& s, Texture t) {
  s.textures.push_back(std::move(t));
  return static_cast<int>(s.textures.size()) - 1;
}

void Add(Scene& s, Mesh m, int texture, int object_id, const Motion& motion = {},
         const C3& colour = C3::Ones()) {
  m.texture = texture;
  m.object_id = object_id;
  m.motion = motion;
  m.colour = colour;
  s.meshes.push_back(std::move(m));
}

Motion Sway(double ax, double ay, double period, double phase) {
  Motion m;
  m.amplitude = V3(ax, ay, 0);
  m.period_frames = period;
  m.phase = phase;
  return m;
}

Scene DefaultScene() {
  Scene s;
  s.name = "default";
  s.viewpoint = V3(0, 1.2, 0);
  s.roi.centre = V3(0, 1.6, -6.75);
  s.roi.extents = V3(9.0, 4.5, 10.5);
  s.behind_screen_fraction = 0.1;
  s.placement_pitch_deg = 12.0;
  const int ground = AddTexture(s, MakeNoiseTexture("ground", 512, C3(0.25f, 0.35f, 0.15f),
                                                    C3(0.75f, 0.7f, 0.45f), 11, 16, 5));
  const int marble = AddTexture(s, MakeNoiseTexture("marble", 256, C3(0.2f, 0.2f, 0.5f),
                                                    C3(0.95f, 0.9f, 0.8f), 12, 6, 5));
  const int checker = AddTexture(s, MakeCheckerTexture("checker", 256, 8, C3(0.9f, 0.85f, 0.2f),
                                                       C3(0.6f, 0.1f, 0.1f), 13));
  const int bark = AddTexture(s, MakeNoiseTexture("bark", 256, C3(0.3f, 0.15f, 0.05f),
                                                  C3(0.8f, 0.6f, 0.3f), 14, 12, 4));
  Add(s, MakeQuad("ground", V3(0, 0, -7.0), V3(9, 0, 0), V3(0, 0, -7.5), 18, 15), ground, 0);
  // Objects from 1.5 m to 12 m in front of the viewpoint, spread left and right.
  struct Placed {
    double x, z, size;
    int kind;  // 0 sphere, 1 box, 2 cylinder, 3 glider (flat box)
  };
  const Placed placed[] = {{-0.5, -1.5, 0.35, 0}, {0.7, -2.3, 0.45, 1}, {-1.4, -3.2, 0.5, 2},
                           {1.6, -4.0, 0.6, 0},  {-0.2, -5.0, 0.7, 3}, {-2.6, -6.0, 0.8, 1},
                           {2.6, -6.8, 0.7, 2},  {0.5, -7.8, 0.9, 0},  {-1.8, -9.0, 1.0, 3},
                           {2.0, -10.0, 1.1, 1}, {-0.6, -11.0, 1.0, 2}, {1.0, -12.0, 1.2, 0}};
  int id = 1;
  for (const Placed& p : placed) {
    const Motion motion = Sway(0.08 * p.size, 0.05 * p.size, 40 + 7 * id, 0.7 * id);
    const std::string name = "object" + std::to_string(id);
    switch (p.kind) {
      case 0:
        Add(s, MakeSphere(name, V3(p.x, 0.3 + p.size, p.z), p.size, 96, 48, 2), marble, id, motion);
        break;
      case 1:
        Add(s, MakeBox(name, V3(p.x, 0.5 * p.size + 0.05, p.z), V3(p.size, p.size, p.size), 1), checker, id, motion);
        break;
      case 2:
        Add(s, MakeCylinder(name, V3(p.x, 0, p.z), 0.35 * p.size, 2.2 * p.size, 96, 2), bark, id, motion);
        break;
      default:  // a "sunglider": a wide thin wing hovering above the ground
        Add(s, MakeBox(name, V3(p.x, 1.4 + p.size, p.z), V3(2.4 * p.size, 0.12 * p.size, 0.9 * p.size), 2),
            checker, id, motion, C3(0.9f, 1.0f, 1.0f));
        break;
    }
    ++id;
  }
  return s;
}

Scene TowersScene() {
  Scene s;
  s.name = "towers";
  s.viewpoint = V3(0, 1.4, 0);
  s.roi.centre = V3(0, 2.0, -5.85);
  s.roi.extents = V3(7.0, 4.5, 7.7);
  s.behind_screen_fraction = 0.1;
  s.placement_pitch_deg = 12.0;
  const int ground = AddTexture(s, MakeCheckerTexture("tiles", 512, 16, C3(0.75f, 0.75f, 0.7f),
                                                      C3(0.3f, 0.3f, 0.35f), 21));
  const int stone = AddTexture(s, MakeNoiseTexture("stone", 256, C3(0.35f, 0.3f, 0.3f),
                                                   C3(0.9f, 0.8f, 0.65f), 22, 10, 5));
  const int glass = AddTexture(s, MakeCheckerTexture("windows", 256, 12, C3(0.2f, 0.4f, 0.7f),
                                                     C3(0.85f, 0.9f, 0.95f), 23, 0.3f));
  Add(s, MakeQuad("ground", V3(0, 0, -6.0), V3(7, 0, 0), V3(0, 0, -5.0), 5, 4), ground, 0);
  int id = 1;
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) {
      const double z = -2.0 - row * 2.5;
      const double x = -2.7 + col * 1.8 + (row % 2) * 0.6;
      const double h = 0.8 + 0.45 * ((row * 7 + col * 3) % 5);
      const Motion motion = Sway(0.0, 0.06 * h, 30 + 5 * id, 0.9 * id);
      const std::string name = "tower" + std::to_string(id);
      if ((row + col) % 2 == 0) {
        Add(s, MakeBox(name, V3(x, 0.5 * h, z), V3(0.6, h, 0.6), 2), glass, id, motion);
      } else {
        Add(s, MakeCylinder(name, V3(x, 0, z), 0.32, h, 48, 2), stone, id, motion);
      }
      ++id;
    }
  }
  return s;
}

// World z of the `layers` planes, front to back.
const double kLayerDepths[] = {0.25, 0.0, -0.2, -0.4};

Scene LayersScene() {
  Scene s;
  s.name = "layers";
  s.viewpoint = V3(0, 0, 2.0);
  s.roi.centre = V3(0, 0, 0);
  s.roi.extents = V3(1.6, 0.9, 0.8);
  s.behind_screen_fraction = 0.0;  // the z = 0 plane lies exactly on the screen
  s.lighting.direction_to_light = V3(0, 0, 1);  // planes face the light: uniform shading
  const int tex[4] = {
      AddTexture(s, MakeCheckerTexture("front", 256, 8, C3(0.95f, 0.5f, 0.2f), C3(0.2f, 0.1f, 0.05f), 31)),
      AddTexture(s, MakeCheckerTexture("screen", 256, 8, C3(0.9f, 0.9f, 0.9f), C3(0.1f, 0.1f, 0.1f), 32)),
      AddTexture(s, MakeCheckerTexture("middle", 256, 8, C3(0.3f, 0.8f, 0.3f), C3(0.05f, 0.2f, 0.05f), 33)),
      AddTexture(s, MakeCheckerTexture("back", 256, 8, C3(0.3f, 0.5f, 0.95f), C3(0.05f, 0.1f, 0.3f), 34))};
  // Each plane shows part of itself: the back wall fills the view, the others are strips.
  const V3 centre[4] = {V3(-0.5, 0.1, kLayerDepths[0]), V3(0.0, -0.05, kLayerDepths[1]),
                        V3(0.45, 0.05, kLayerDepths[2]), V3(0, 0, kLayerDepths[3])};
  const V3 half_u[4] = {V3(0.18, 0, 0), V3(0.2, 0, 0), V3(0.25, 0, 0), V3(1.3, 0, 0)};
  const V3 half_v[4] = {V3(0, 0.25, 0), V3(0, 0.3, 0), V3(0, 0.35, 0), V3(0, 0.75, 0)};
  const char* names[4] = {"front", "screen", "middle", "back"};
  for (int i = 0; i < 4; ++i) {
    const double scale = half_u[i].x() * 10;  // checker squares of 0.05 m … 0.13 m
    Add(s, MakeQuad(names[i], centre[i], half_u[i], half_v[i], scale / 2, scale * half_v[i].y() / half_u[i].x() / 2),
        tex[i], i + 1);
  }
  return s;
}

Scene ScreenScene() {
  Scene s;
  s.name = "screen";
  s.viewpoint = V3(0, 0, 2.0);
  s.roi.centre = V3(0, 0, 0);
  s.roi.extents = V3(1.6, 0.9, 0.2);
  s.behind_screen_fraction = 0.0;
  s.lighting.direction_to_light = V3(0, 0, 1);
  // 64×36 texels over the plane: on lfd72 a texel is ~25 mm, many module pixels wide.
  const int t = AddTexture(s, MakeCoarseTexture("coarse", 64, 36, 41));
  Add(s, MakeQuad("plane", V3(0, 0, 0), V3(0.8, 0, 0), V3(0, 0.45, 0)), t, 1);
  return s;
}


// The fair input for the thesis' telepresence figures (3.7): a person-sized figure of
// primitives standing 1.75 m from the rig before a static textured room; only the figure moves,
// and only a little (a nodding head, a swaying torso, one gesturing forearm) — as a person
// talking on a video call. World: metres, the rig's viewpoint at the origin 1.5 m above the
// floor, looking along −z.
Scene TelepresenceScene() {
  Scene s;
  s.name = "telepresence";
  s.viewpoint = V3(0, 1.5, 0);
  s.roi.centre = V3(0, 1.15, -2.4);
  s.roi.extents = V3(2.6, 2.3, 2.4);
  s.behind_screen_fraction = 0.0;
  const int wall = AddTexture(s, MakeNoiseTexture("wallpaper", 256, C3(0.55f, 0.5f, 0.42f), C3(0.8f, 0.76f, 0.66f), 51, 8, 3));
  const int floor = AddTexture(s, MakeCheckerTexture("floorboards", 256, 8, C3(0.45f, 0.3f, 0.18f), C3(0.6f, 0.42f, 0.25f), 52));
  const int books = AddTexture(s, MakeCheckerTexture("books", 256, 6, C3(0.7f, 0.2f, 0.15f), C3(0.2f, 0.3f, 0.6f), 53));
  const int picture = AddTexture(s, MakeNoiseTexture("picture", 256, C3(0.1f, 0.3f, 0.5f), C3(0.9f, 0.8f, 0.3f), 54, 10, 4));
  const int skin = AddTexture(s, MakeNoiseTexture("skin", 128, C3(0.78f, 0.56f, 0.45f), C3(0.88f, 0.68f, 0.56f), 55, 4, 2));
  const int shirt = AddTexture(s, MakeNoiseTexture("shirt", 128, C3(0.2f, 0.35f, 0.6f), C3(0.35f, 0.5f, 0.75f), 56, 6, 3));
  const int cloth = AddTexture(s, MakeNoiseTexture("trousers", 128, C3(0.12f, 0.12f, 0.16f), C3(0.3f, 0.3f, 0.35f), 57, 6, 3));
  const int hair = AddTexture(s, MakeNoiseTexture("hair", 128, C3(0.15f, 0.09f, 0.05f), C3(0.32f, 0.2f, 0.1f), 58, 12, 3));
  // The room: floor, back wall, side walls, a bookshelf and a picture (static: object 0).
  Add(s, MakeQuad("floor", V3(0, 0, -2.2), V3(2.2, 0, 0), V3(0, 0, -1.6), 6, 4), floor, 0);
  Add(s, MakeQuad("back wall", V3(0, 1.6, -3.8), V3(2.2, 0, 0), V3(0, 1.6, 0), 4, 3), wall, 0);
  Add(s, MakeQuad("left wall", V3(-2.2, 1.6, -2.2), V3(0, 0, -1.6), V3(0, 1.6, 0), 3, 3), wall, 0);
  Add(s, MakeQuad("right wall", V3(2.2, 1.6, -2.2), V3(0, 0, 1.6), V3(0, 1.6, 0), 3, 3), wall, 0);
  Add(s, MakeQuad("ceiling", V3(0, 3.2, -2.2), V3(2.2, 0, 0), V3(0, 0, 1.6), 1, 1), wall, 0, {}, C3(0.9f, 0.9f, 0.9f));
  Add(s, MakeBox("bookshelf", V3(-1.3, 0.9, -3.6), V3(1.0, 1.8, 0.35), 2), books, 0);
  Add(s, MakeQuad("picture", V3(1.1, 1.6, -3.79), V3(0.45, 0, 0), V3(0, 0.32, 0)), picture, 0);
  // The figure, 1.75 m tall, 1.75 m from the rig. Objects 1…: head, torso, arms, legs.
  const double z = -1.75;
  const Motion nod = Sway(0.004, 0.012, 18, 0.0);       // talking: the head bobs
  const Motion breathe = Sway(0.006, 0.004, 60, 1.0);  // the body sways a little
  const Motion gesture = Sway(0.05, 0.06, 32, 0.4);    // the right forearm and hand gesture
  Add(s, MakeSphere("head", V3(0, 1.63, z), 0.11, 48, 24, 1), skin, 1, nod);
  Add(s, MakeSphere("hair", V3(0, 1.67, z - 0.02), 0.105, 48, 24, 2), hair, 1, nod);
  Add(s, MakeCylinder("neck", V3(0, 1.45, z), 0.05, 0.09, 24, 1), skin, 2, breathe);
  Add(s, MakeBox("torso", V3(0, 1.17, z), V3(0.40, 0.56, 0.22), 2), shirt, 2, breathe);
  Add(s, MakeCylinder("left upper arm", V3(-0.25, 1.0, z), 0.05, 0.42, 24, 1), shirt, 3, breathe);
  Add(s, MakeCylinder("left forearm", V3(-0.25, 0.74, z), 0.04, 0.27, 24, 1), skin, 3, breathe);
  Add(s, MakeCylinder("right upper arm", V3(0.25, 1.06, z), 0.05, 0.36, 24, 1), shirt, 4, breathe);
  Add(s, MakeBox("right forearm", V3(0.27, 1.05, z + 0.14), V3(0.07, 0.07, 0.28), 1), skin, 4, gesture);
  Add(s, MakeSphere("right hand", V3(0.27, 1.07, z + 0.31), 0.05, 24, 12, 1), skin, 4, gesture);
  Add(s, MakeBox("hips", V3(0, 0.85, z), V3(0.36, 0.18, 0.2), 1), cloth, 5);
  Add(s, MakeCylinder("left leg", V3(-0.1, 0, z), 0.075, 0.8, 24, 1), cloth, 5);
  Add(s, MakeCylinder("right leg", V3(0.1, 0, z), 0.075, 0.8, 24, 1), cloth, 5);
  return s;
}

// Content made to defeat depth estimation, not for it (issue 27: all-in-focus tuned on noise
// textures failed on an external capture of this kind): exactly periodic patterns (a checker
// floor, a brick wall), large untextured areas (a plain panel, a plain sphere), specular
// highlights that move with the viewer, thin poles and a rail a few pixels wide, and a finely
// textured backdrop 12 m behind the region of interest — about 3 m behind the screen once
// placed, far outside the display's comfortable range.
Scene CourtyardScene() {
  Scene s;
  s.name = "courtyard";
  s.viewpoint = V3(0, 1.3, 0);
  s.roi.centre = V3(0, 1.2, -4.0);
  s.roi.extents = V3(5.0, 2.8, 4.0);
  s.behind_screen_fraction = 0.1;
  s.placement_pitch_deg = 8.0;
  const int floor = AddTexture(s, MakeRegularCheckerTexture("checker floor", 256, 8, C3(0.85f, 0.85f, 0.8f),
                                                            C3(0.15f, 0.15f, 0.2f)));
  const int bricks = AddTexture(s, MakeBrickTexture("bricks", 512, 16, C3(0.62f, 0.27f, 0.18f),
                                                    C3(0.82f, 0.8f, 0.74f), 61));
  const int leaves = AddTexture(s, MakeNoiseTexture("backdrop", 1024, C3(0.1f, 0.3f, 0.12f),
                                                    C3(0.75f, 0.85f, 0.5f), 62, 48, 4));
  const int marble = AddTexture(s, MakeNoiseTexture("marble", 256, C3(0.35f, 0.1f, 0.1f),
                                                    C3(0.9f, 0.55f, 0.45f), 63, 6, 4));
  const int metal = AddTexture(s, MakeRegularCheckerTexture("stripes", 64, 16, C3(0.75f, 0.75f, 0.78f),
                                                            C3(0.35f, 0.35f, 0.4f)));
  Add(s, MakeQuad("backdrop", V3(0, 5.0, -16.0), V3(16, 0, 0), V3(0, 8.0, 0), 6, 3), leaves, 0);
  Add(s, MakeQuad("checker floor", V3(0, 0, -5.0), V3(3.5, 0, 0), V3(0, 0, -3.5), 3.5, 3.5), floor, 0);
  Add(s, MakeQuad("brick wall", V3(-1.3, 1.3, -5.6), V3(1.3, 0, 0), V3(0, 1.3, 0), 1.3, 1.3), bricks, 1);
  Add(s, MakeQuad("plain panel", V3(1.4, 1.2, -4.8), V3(0.9, 0, 0), V3(0, 1.0, 0)), -1, 2, {},
      C3(0.78f, 0.76f, 0.72f));
  Mesh glossy = MakeSphere("glossy sphere", V3(-0.8, 0.5, -3.0), 0.45, 96, 48, 2);
  glossy.specular = 0.6f;
  glossy.shininess = 60.0f;
  Add(s, std::move(glossy), marble, 3);
  Mesh shiny = MakeSphere("plain shiny sphere", V3(0.9, 0.4, -2.7), 0.38, 96, 48);
  shiny.specular = 0.9f;
  shiny.shininess = 120.0f;
  Add(s, std::move(shiny), -1, 4, {}, C3(0.25f, 0.35f, 0.6f));
  // Thin poles (2 cm across: a few pixels in the cameras) and a rail between them.
  for (int k = 0; k < 9; ++k) {
    Add(s, MakeCylinder("pole" + std::to_string(k), V3(-2.0 + 0.5 * k, 0, -3.6), 0.012, 1.9, 12, 4), metal, 5);
  }
  Add(s, MakeBox("rail", V3(0, 1.0, -3.6), V3(4.1, 0.02, 0.02), 8), metal, 5);
  return s;
}

}  // namespace

std::vector<std::string> BuiltinSceneNames() {
  return {"courtyard", "default", "layers", "screen", "telepresence", "towers"};
}

bool IsBuiltinScene(const std::string& name) {
  for (const auto& n : BuiltinSceneNames()) {
    if (n == name) return true;
  }
  return false;
}

Scene MakeBuiltinScene(const std::string& name) {
  if (name == "default") return DefaultScene();
  if (name == "towers") return TowersScene();
  if (name == "courtyard") return CourtyardScene();
  if (name == "layers") return LayersScene();
  if (name == "screen") return ScreenScene();
  if (name == "telepresence") return TelepresenceScene();
  ThrowInputError("unknown scene \"{}\" (expected a scene JSON file, a .gltf/.glb/.obj model, or "
                  "one of: courtyard, default, layers, screen, telepresence, towers)",
                  name);
}

std::vector<double> LayersPlaneDepths() { return {std::begin(kLayerDepths), std::end(kLayerDepths)}; }

}  // namespace lfd
