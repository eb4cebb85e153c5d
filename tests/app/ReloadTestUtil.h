// Stepping an in-process Simulation while its file watcher handles a saved edit.
#pragma once

#include <chrono>
#include <thread>

#include "Simulation.h"

namespace apptest {

// Steps until the watcher's change has been handled (applied or rejected); false on timeout.
inline bool stepUntilReloadHandled(sph::app::Simulation& sim,
                                   std::chrono::milliseconds timeout = std::chrono::milliseconds(4000)) {
    using Clock = std::chrono::steady_clock;
    const sph::app::ReloadStatus before = sim.reloadStatus();
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
        sim.advanceFrame();
        const sph::app::ReloadStatus& now = sim.reloadStatus();
        if (now.reloads != before.reloads || now.failures != before.failures) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
}

}  // namespace apptest
