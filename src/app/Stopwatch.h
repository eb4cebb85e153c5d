// Wall-clock milliseconds for the program's own per-frame timers.
#pragma once

#include <chrono>

namespace sph::app {

using Clock = std::chrono::steady_clock;

inline double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace sph::app
