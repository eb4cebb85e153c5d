// The window's two ways back to the start, and the watchdog's message: restart keeps the
// parameters in use, reload takes the script's; the published status says which parameters
// differ from the script; a run stopped by the watchdog clears its message once it steps again.
#include <doctest/doctest.h>

#include <chrono>
#include <memory>

#include "AppTestUtil.h"
#include "Simulation.h"
#include "SimulationThread.h"

using namespace sph::app;
using std::chrono::milliseconds;

namespace {

std::unique_ptr<Simulation> tank() {
    return std::make_unique<Simulation>(apptest::testScene("small_tank.lua").string(),
                                        sph::script::Overrides{{"particles", "300"}, {"threads", "1"}});
}

bool waitFor(SimulationThread& thread, const std::function<bool(const SimFrame&)>& pred) {
    return apptest::waitUntil([&] {
        thread.frames().acquire();
        return pred(thread.frames().front());
    }, milliseconds(10000), milliseconds(2));
}

}  // namespace

TEST_CASE("restart keeps the edited parameters, reload takes the script's, and the status says which differ") {
    SimulationThread::Options options;
    options.realTime = false;
    SimulationThread thread(tank(), options);
    const sph::ParamInfo& viscosity = *sph::findParam("viscosity");
    REQUIRE(waitFor(thread, [](const SimFrame& f) { return f.status.frame >= 5; }));
    const double script = viscosity.get(thread.frames().front().status.scriptParams);
    thread.setParam(viscosity, 0.2);
    REQUIRE(waitFor(thread, [&](const SimFrame& f) { return viscosity.get(f.status.params) == 0.2; }));
    CHECK(viscosity.get(thread.frames().front().status.scriptParams) == script);  // the script is unchanged

    const int resets = thread.frames().front().status.resets;
    thread.setPaused(true);  // so that the restarted run stays at its first frame
    thread.restart();
    REQUIRE(waitFor(thread, [&](const SimFrame& f) { return f.status.resets == resets + 1; }));
    CHECK(viscosity.get(thread.frames().front().status.params) == 0.2);  // kept
    CHECK(thread.frames().front().status.frame == 0);                   // but the particles start again

    thread.reset();
    REQUIRE(waitFor(thread, [&](const SimFrame& f) { return f.status.resets == resets + 2; }));
    CHECK(viscosity.get(thread.frames().front().status.params) == script);  // the script's again
    thread.stop();
}

TEST_CASE("the watchdog's message clears once the run is resumed and steps again") {
    SimulationThread::Options options;
    options.realTime = false;
    SimulationThread thread(tank(), options);
    REQUIRE(waitFor(thread, [](const SimFrame& f) { return f.status.frame >= 25; }));
    const sph::SolverParams good = thread.frames().front().status.params;
    thread.post([](Simulation& sim) {
        sph::SolverParams p = sim.solver().params();
        p.stiffness = 1e6;  // a stable step below the step floor: the step collapses at once
        p.minTimeStep = 1e-3;
        sim.setParams(p);
    });
    REQUIRE(waitFor(thread, [](const SimFrame& f) { return f.status.diverged; }));
    CHECK_FALSE(thread.frames().front().status.runError.empty());
    // The user puts the parameters right and resumes.
    thread.post([good](Simulation& sim) { sim.setParams(good); });
    thread.togglePause();
    const int stopped = thread.frames().front().status.frame;
    REQUIRE(waitFor(thread, [&](const SimFrame& f) { return f.status.frame > stopped + 2; }));
    CHECK(thread.frames().front().status.runError.empty());
    CHECK_FALSE(thread.frames().front().status.paused);
    thread.stop();
}
