#pragma once
// The renders `lfd scene` writes (formats in docs/formats.md): rig captures (a capture
// folder later issues read, as they will read captures from real cameras), display module
// images, and eye views. Folders are written to a staging folder and renamed when complete.

#include <filesystem>

#include <Eigen/Core>

#include "lfd/capture/rig.h"
#include "lfd/display/depth_retarget.h"
#include "lfd/display/display.h"
#include "lfd/scene/renderers.h"
#include "lfd/scene/scene.h"

namespace lfd {

// The rig moved into the scene: the centroid of its camera centres goes to the scene's
// viewpoint; the scene's region of interest is attached.
Rig PlaceRigInScene(const Rig& rig, const Scene& scene);

// The rig moved so that, once the scene is placed in `display` (DisplayFromWorld), its cameras
// stand on the display's observer line, as the conversion assumes (thesis 2.7.2, Figure 2.9):
// the rig's own origin (its scene centre) goes to the screen centre and the rig is scaled by
// observer distance / RigDistance, so a rig that spans the display's field of view from its
// scene centre covers the viewing zone. Orientations follow the rig; the images of a scaled
// pinhole rig are those of the original. The scene's region of interest is attached.
Rig PlaceRigOnObserverLine(const Rig& rig, const Scene& scene, const Display& display);

// Renders every camera of `placed_rig` over `frames` frames (the scene's objects move along
// their motion paths) into `out`: capture.json, rig.json, frames/NNNNNN/<camera>.png and
// <camera>.depth.pfm. Colours average `sampling`'s rays per pixel (renderers.h PixelSampling).
void WriteRigCapture(const Scene& scene, const Rig& placed_rig, int frames, const std::filesystem::path& out,
                     const PixelSampling& sampling = {});

// Renders modules [first, last) of `display` along their rendering rays into `out`:
// render.json, module_NNN.png and module_NNN.depth.pfm. One module is held in memory at a time.
// With `retarget`, the scene is placed at the screen-filling scale (PlacedFromWorld) and
// every ray followed through the retargeting (renderers.h RetargetedTracing): exact ground
// truth of the retargeted light field, depth in display z; retarget.json holds the function.
void WriteDisplayRender(const Scene& scene, const Display& display, int first, int last,
                        const std::filesystem::path& out, const DepthRetarget* retarget = nullptr,
                        const PixelSampling& sampling = {});

// A pinhole view from `eye` (display mm) through the screen, written as PNG (and the depth
// as PFM when depth_out is not empty); through `retarget` as above.
void WriteEyeView(const Scene& scene, const Display& display, const Eigen::Vector3d& eye, int width,
                  int height, const std::filesystem::path& png, const std::filesystem::path& depth_out,
                  const DepthRetarget* retarget = nullptr, const PixelSampling& sampling = {});

}  // namespace lfd
