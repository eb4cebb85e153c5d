// The live desktop simulator: a GLFW window drawing the newest frame of a simulation that
// runs on its own thread, with Dear ImGui panels to steer it (see WindowRun.cpp for the keys).
#pragma once

#include <vector>

#include "Options.h"

namespace sph::app {

// runWindow's answer when no window could be opened (no usable display or no GL 3.3 core
// context): nothing was simulated, and the caller may run headless instead.
inline constexpr int kExitNoWindow = -1;

// Runs until the window is closed (or --quit-after-frames); returns the program's exit code.
int runWindow(const RunOptions& options);

struct KeyBinding {
    const char* keys;
    const char* action;
};
// The bindings the window handles, for the help overlay.
const std::vector<KeyBinding>& keyBindings();

}  // namespace sph::app
