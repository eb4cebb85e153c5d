// The headless run: simulate N frames, render them offscreen (OSMesa), write images, particle
// files and the stats CSV, and print the paper's tables.
#pragma once

#include "Options.h"

namespace sph::app {

// Exit codes of the program.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;  // bad option or scene
inline constexpr int kExitDiverged = 3;  // NaN, particles lost, runaway density, collapsed step

int runHeadless(const RunOptions& options);

}  // namespace sph::app
