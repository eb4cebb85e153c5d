// The progress line on stderr during long runs: frames done, simulated time, rate, ETA.
#pragma once

#include <chrono>

#include "Stopwatch.h"

namespace sph::app {

class Progress {
public:
    Progress(int totalFrames, double fps, bool enabled);
    void update(int frame, double simulatedTime);  // prints at most twice a second
    void finish();

private:
    int total_;
    double fps_;
    bool enabled_, tty_;
    bool printed_ = false;
    Clock::time_point start_, last_;
};

}  // namespace sph::app
