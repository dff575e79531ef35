#pragma once
// The built-in procedural scenes (no files):
//  - default: about 10 m deep, a textured ground and textured objects from about 1.5 m to
//    12 m in front of the viewer (our "Sungliders", thesis 4.6.1);
//  - towers: about 7.7 m deep, towers on a ground (our "Zenith");
//  - layers: textured fronto-parallel planes at known depths, one exactly on the screen plane;
//  - screen: one textured plane on the screen plane, filling a 16:9 screen;
//  - courtyard: content that defeats depth estimation — periodic checkers and bricks, plain
//    untextured areas, specular spheres, thin poles, a textured backdrop far behind the screen;
//  - telepresence: a person-sized figure before a room (thesis 3.7).

#include <string>
#include <vector>

#include "lfd/scene/scene.h"

namespace lfd {

std::vector<std::string> BuiltinSceneNames();
bool IsBuiltinScene(const std::string& name);
// InputError listing the known scenes when `name` is not one.
Scene MakeBuiltinScene(const std::string& name);

// The world z of each plane of `layers`, front to back; the ROI centre is z = 0 and the scene
// places it exactly on the screen.
std::vector<double> LayersPlaneDepths();

}  // namespace lfd
