// The window's view of the scene's probes: the Probes panel, which plots each probe's recent
// samples.
#pragma once

#include "SimulationThread.h"

namespace sph::app {

// The Probes tab: each probe's recent samples as a plot with its last value and range, and
// where the samples are written.
void drawProbesPanel(const ProbeView& probes);

}  // namespace sph::app
