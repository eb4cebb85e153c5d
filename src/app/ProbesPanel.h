// The window's view of the scene's probes: markers in the 3D view and the Probes panel, which
// plots each probe's recent samples.
#pragma once

#include "SimulationThread.h"

struct ImDrawList;

namespace sph::render {
class Camera;
}

namespace sph::app {

// The Probes panel (a window of its own; nothing when the scene has no probes). w and h are
// the work area's size, for its first placement.
void drawProbesWindow(const ProbeView& probes, float w, float h);

// A marker per probe, projected with the view's camera onto a display of width x height:
// a circle at a pressure probe, the vertical line of a height probe up to its last reading,
// a square at the centre of a force probe's obstacle. Labelled with the probe's name.
void drawProbeMarkers(ImDrawList* list, const SimFrame& frame, const render::Camera& camera, float width,
                      float height);

}  // namespace sph::app
