#include "FrameLoop.h"

#include "Stopwatch.h"

namespace sph::app {

FrameStep stepFrame(Simulation& sim, const std::function<void()>& betweenSteps) {
    const auto t0 = Clock::now();
    FrameStep step;
    FrameRecord& rec = step.record;
    rec.stats = sim.advanceFrame(betweenSteps);
    rec.totalMs = msSince(t0);
    rec.fluidParticles = sim.solver().fluidCount();
    rec.obstacleParticles = sim.solver().obstacleCount();
    rec.reloads = sim.reloadStatus().reloads;
    step.divergence = sim.divergence(rec.stats);
    return step;
}

SolverFrame stepFrame(Solver& solver, double frameEnd) {
    const auto t0 = Clock::now();
    SolverFrame step;
    step.stats = solver.advanceTo(frameEnd);
    step.wallMs = msSince(t0);
    step.divergence = solver.divergence(step.stats.last);
    return step;
}

}  // namespace sph::app
