// Edits from the GUI travel as commands and take effect between solver steps; the simulation
// thread pauses, steps, resets and keeps to the wall clock.
#include <doctest/doctest.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>

#include "AppTestUtil.h"
#include "CommandQueue.h"
#include "Simulation.h"
#include "SimulationThread.h"

using namespace sph::app;
using apptest::Clock;
using apptest::waitUntil;
using std::chrono::milliseconds;

namespace {

// The test tank, small and single-threaded so that it steps in well under a millisecond.
std::unique_ptr<Simulation> smallTank(int particles = 300) {
    return std::make_unique<Simulation>(apptest::testScene("small_tank.lua").string(),
                                        sph::script::Overrides{{"particles", std::to_string(particles)}, {"threads", "1"}});
}

double meanFluidVy(const Simulation& sim) {
    const sph::ParticleSet& p = sim.solver().particles();
    double sum = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (p.isFluid(i)) sum += p.velocity[i].y;
    return sum / static_cast<double>(sim.solver().fluidCount());
}

// Takes published frames until one satisfies pred (or the timeout passes).
bool waitForFrame(SimulationThread& thread, const std::function<bool(const SimFrame&)>& pred,
                  milliseconds timeout = milliseconds(5000)) {
    return waitUntil([&] {
        thread.frames().acquire();
        return pred(thread.frames().front());
    }, timeout, milliseconds(1));
}

}  // namespace

TEST_CASE("the command queue runs commands in order, coalesces repeated edits and survives failing ones") {
    auto sim = smallTank(100);
    CommandQueue queue;
    std::vector<int> log;
    queue.push([&](Simulation&) { log.push_back(1); });
    queue.push([&](Simulation&) { log.push_back(2); }, "slider");
    const auto t3 = queue.push([&](Simulation&) { log.push_back(3); }, "slider");  // replaces 2
    queue.push([&](Simulation&) { throw std::runtime_error("bad value"); });
    queue.push([&](Simulation&) { log.push_back(4); }, "other");
    const auto t5 = queue.push([&](Simulation&) { log.push_back(5); }, "slider");  // not the last: queued
    std::vector<std::string> errors;
    CHECK(queue.applyAll(*sim, [&](const std::string& e) { errors.push_back(e); }) == 5);
    CHECK(log == std::vector<int>{1, 3, 4, 5});
    REQUIRE(errors.size() == 1);
    CHECK(errors[0] == "bad value");
    CHECK(queue.applied() == t5);
    CHECK(t3 < t5);
    CHECK(queue.empty());

    // A waiting simulation thread wakes for a command and for close().
    std::thread waker([&] {
        std::this_thread::sleep_for(milliseconds(20));
        queue.push([](Simulation&) {});
    });
    const auto t0 = Clock::now();
    CHECK(queue.waitFor(std::chrono::seconds(5)));
    CHECK(Clock::now() - t0 < std::chrono::seconds(2));
    waker.join();
    queue.applyAll(*sim);
    queue.close();
    CHECK(queue.waitFor(std::chrono::seconds(5)));
}

TEST_CASE("a parameter change through the command queue takes effect between steps") {
    auto edited = smallTank(), reference = smallTank();
    edited->advanceFrame();
    reference->advanceFrame();
    REQUIRE(meanFluidVy(*edited) == doctest::Approx(meanFluidVy(*reference)));

    CommandQueue queue;
    const auto ticket = queue.push([](Simulation& s) {
        sph::SolverParams p = s.solver().params();
        p.gravityY = 60.0;  // strongly upwards
        s.setParams(p);
    });
    // Queued but not yet applied: the solver still has the old gravity.
    CHECK(edited->solver().params().gravityY == doctest::Approx(-9.8));

    int stepsBeforeApplied = -1, steps = 0;
    const double timeBefore = edited->solver().time();
    for (int f = 0; f < 3; ++f) {
        edited->advanceFrame([&] {
            if (queue.applyAll(*edited) > 0) stepsBeforeApplied = steps;
            ++steps;
        });
        reference->advanceFrame();
    }
    CHECK(queue.applied() == ticket);
    CHECK(stepsBeforeApplied == 0);  // at the first step boundary, not at the end of a frame
    CHECK(edited->solver().params().gravityY == doctest::Approx(60.0));
    CHECK(edited->solver().time() > timeBefore);
    CHECK(edited->frame() == 4);  // the run went on: nothing was rebuilt
    // 3 frames of 1/120 s with ~70 m/s^2 more upward acceleration: ~1.7 m/s faster upwards.
    const double dv = meanFluidVy(*edited) - meanFluidVy(*reference);
    CHECK(dv > 1.0);
    CHECK(dv < 2.5);
}

TEST_CASE("a rejected parameter edit changes nothing") {
    auto sim = smallTank(100);
    const sph::SolverParams before = sim->solver().params();
    CommandQueue queue;
    queue.push([](Simulation& s) {
        sph::SolverParams p = s.solver().params();
        p.smoothingRadius = 1e-3;  // smaller than the particle spacing
        p.gravityY = 5.0;
        s.setParams(p);
    });
    std::string error;
    queue.applyAll(*sim, [&](const std::string& e) { error = e; });
    CHECK(error.find("smoothing_radius") != std::string::npos);
    CHECK(sim->solver().params().gravityY == before.gravityY);
    CHECK(sim->solver().params().smoothingRadius == before.smoothingRadius);
}

TEST_CASE("the simulation thread applies edits, pauses, steps and resets") {
    SimulationThread::Options options;
    options.realTime = false;
    SimulationThread thread(smallTank(), options);

    // It runs by itself.
    REQUIRE(waitForFrame(thread, [](const SimFrame& f) { return f.status.frame >= 5; }));

    // A slider edit: the published parameters follow once the command has run.
    const auto& gravity = *sph::findParam("gravity_y");
    const auto ticket = thread.setParam(gravity, 3.0);
    REQUIRE(waitForFrame(thread, [&](const SimFrame& f) { return f.status.appliedCommand >= ticket; }));
    CHECK(thread.frames().front().status.params.gravityY == doctest::Approx(3.0));

    // A rejected edit is reported, and the run goes on with the old value.
    const auto bad = thread.setParam(*sph::findParam("smoothing_radius"), 1e-3);
    REQUIRE(waitForFrame(thread, [&](const SimFrame& f) { return f.status.appliedCommand >= bad; }));
    CHECK(thread.frames().front().status.commandError.find("smoothing_radius") != std::string::npos);
    CHECK(thread.frames().front().status.params.smoothingRadius == doctest::Approx(0.2));

    // Pause: the frame number stops.
    thread.setPaused(true);
    REQUIRE(waitForFrame(thread, [](const SimFrame& f) { return f.status.paused; }));
    const int pausedAt = thread.frames().front().status.frame;
    std::this_thread::sleep_for(milliseconds(100));
    thread.frames().acquire();
    CHECK(thread.frames().front().status.frame == pausedAt);

    // Step: exactly one output frame, still paused.
    thread.step();
    REQUIRE(waitForFrame(thread, [&](const SimFrame& f) { return f.status.frame == pausedAt + 1 && f.status.paused; }));
    std::this_thread::sleep_for(milliseconds(50));
    thread.frames().acquire();
    CHECK(thread.frames().front().status.frame == pausedAt + 1);

    // Reset: back to frame 0 with the script's parameters.
    thread.reset();
    REQUIRE(waitForFrame(thread, [](const SimFrame& f) { return f.status.resets == 1; }));
    const SimFrame& f = thread.frames().front();
    CHECK(f.status.frame == 0);
    CHECK(f.status.time == 0.0);
    CHECK(f.status.params.gravityY == doctest::Approx(-9.8));
    CHECK(f.status.paused);  // a reset keeps the pause
    CHECK(f.snapshot.fluidCount == 300);

    // A reset with a new value of a scene parameter rebuilds with it.
    thread.reset({{"particles", "200"}});
    REQUIRE(waitForFrame(thread, [](const SimFrame& fr) { return fr.status.resets == 2; }));
    CHECK(thread.frames().front().snapshot.fluidCount == 200);

    thread.setPaused(false);
    REQUIRE(waitForFrame(thread, [](const SimFrame& fr) { return fr.status.frame >= 3 && !fr.status.paused; }));
    thread.stop();
}

TEST_CASE("in real time the simulated time follows the wall clock times the speed and never runs ahead") {
    for (double speed : {1.0, 2.0}) {
        CAPTURE(speed);
        SimulationThread::Options options;
        options.realTime = true;
        options.speed = speed;
        const auto start = Clock::now();
        SimulationThread thread(smallTank(), options);
        double ahead = -1e9;
        double t = 0.0;
        while (Clock::now() - start < milliseconds(500)) {
            if (thread.frames().acquire()) {
                const double wall = std::chrono::duration<double>(Clock::now() - start).count();
                t = thread.frames().front().status.time;
                ahead = std::max(ahead, t - wall * speed);
            }
            std::this_thread::sleep_for(milliseconds(1));
        }
        const double wall = std::chrono::duration<double>(Clock::now() - start).count();
        thread.stop();
        CHECK(ahead <= 1e-3);           // never ahead of the wall clock
        CHECK(t > 0.5 * wall * speed);  // and not far behind it (the small tank is fast)
        MESSAGE("simulated " << t << " s in " << wall << " s of wall time at speed " << speed);
    }
}

TEST_CASE("as fast as possible runs ahead of the wall clock") {
    SimulationThread::Options options;
    options.realTime = false;
    const auto start = Clock::now();
    SimulationThread thread(smallTank(), options);
    std::this_thread::sleep_for(milliseconds(400));
    REQUIRE(waitForFrame(thread, [](const SimFrame& f) { return f.status.frame > 0; }));
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    const double t = thread.frames().front().status.time;
    thread.stop();
    MESSAGE("simulated " << t << " s in " << wall << " s");
    CHECK(t > 1.2 * wall);
}

TEST_CASE("a divergence in the window rewinds to the last good state and pauses with the cause") {
    SimulationThread::Options options;
    options.realTime = false;
    SimulationThread thread(smallTank(), options);
    REQUIRE(waitForFrame(thread, [](const SimFrame& f) { return f.status.frame >= 25; }));
    // A stiffness whose stable step is below the step floor: the step collapses at once.
    thread.post([](Simulation& sim) {
        sph::SolverParams p = sim.solver().params();
        p.stiffness = 1e6;
        p.minTimeStep = 1e-3;
        sim.setParams(p);
    });
    REQUIRE(waitForFrame(thread, [](const SimFrame& f) { return f.status.diverged; }));
    const SimStatus& s = thread.frames().front().status;
    CHECK(s.paused);
    CHECK(s.runError.find("time step collapsed") != std::string::npos);
    CHECK(s.runError.find("stiffness") != std::string::npos);
    CHECK(s.runError.find("rewound to frame") != std::string::npos);
    CHECK(s.frame >= 20);
    CHECK(s.frame % 10 == 0);  // a checkpoint
    CHECK(s.time == doctest::Approx(s.frame / s.fps));
    thread.stop();
}
