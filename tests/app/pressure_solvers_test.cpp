// The two pressure solvers on the validation scenes: water at water's viscosity stays coherent
// (the low-viscosity hard case), DFSPH holds a hydrostatic column at its density tolerance with
// the right floor pressure.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "AppTestUtil.h"
#include "ValidationRuns.h"

using namespace sph::app;

namespace {

std::string validationScene(const char* name) { return (apptest::sourceDir() / "scripts/validation" / name).string(); }

void checkCoherentSurge(const DamBreakResult& r, const char* solver) {
    INFO(solver, ": front RMS ", r.frontFit.rms, " a, spray ", 100.0 * r.maxIsolatedFraction, " %, max speed ",
         r.maxSpeed, " m/s, ", r.cost.failure);
    REQUIRE(r.cost.failure.empty());
    const double ritter = 2.0 * std::sqrt(9.81 * 2.0 * r.columnWidth);
    CHECK(r.maxIsolatedFraction <= 0.01);
    CHECK(r.maxSpeed < 1.5 * ritter);
    CHECK(r.frontFit.rms <= 0.05);
}

}  // namespace

TEST_CASE("the Martin & Moyce surge at water's viscosity stays coherent with the stabilised WCSPH") {
    const DamBreakResult r = runDamBreak(validationScene("dam_break_martin_moyce.lua"),
                                         {{"resolution", "16"}, {"kinematic_viscosity", "1e-6"}});
    checkCoherentSurge(r, "wcsph");
}

TEST_CASE("the Martin & Moyce surge at water's viscosity stays coherent with DFSPH") {
    const DamBreakResult r = runDamBreak(validationScene("dam_break_martin_moyce.lua"),
                                         {{"resolution", "16"}, {"kinematic_viscosity", "1e-6"}, {"pressure_solver", "1"}});
    checkCoherentSurge(r, "dfsph");
    CHECK(r.cost.iterationsPerStep() >= 2.0);  // the solves ran
    CHECK(r.densityErrorMean < 0.002);
}

TEST_CASE("DFSPH holds a hydrostatic column: floor pressure within 1 %, density error at its tolerance") {
    const TankResult r = runTank(validationScene("hydrostatic_tank.lua"),
                                 {{"pressure_solver", std::getenv("PS") ? std::getenv("PS") : "1"}, {"resolution", "16"}, {"duration", "1.0"}});
    INFO("floor pressure error ", 100.0 * r.pressureError(), " %, mean density error ", 100.0 * r.densityErrorMean,
         " %, ", r.cost.failure);
    REQUIRE(r.cost.failure.empty());
    CHECK(std::abs(r.pressureError()) < 0.01);
    CHECK(r.densityErrorMean <= 0.0005);
}
TEST_CASE("zz mm study" * doctest::skip()) {
    const char* a = std::getenv("MA");
    const DamBreakResult r = runDamBreak(validationScene("dam_break_martin_moyce.lua"), {{"resolution", "16"}, {"monaghan_alpha", a}});
    std::printf("alpha %s: front %.4f spray %.4f vmax %.3f fail %s\n", a, r.frontFit.rms, r.maxIsolatedFraction, r.maxSpeed, r.cost.failure.c_str());
}
TEST_CASE("zz tank study" * doctest::skip()) {
    for (const char* res : {"16", "20"})
        for (const char* dur : {"1.0", "3.0"}) {
            const TankResult r = runTank(validationScene("hydrostatic_tank.lua"),
                                         {{"summation_density", "1"}, {"monaghan_alpha", "0"}, {"viscosity_alpha", "0.1"},
                                          {"resolution", res}, {"duration", dur}});
            std::printf("res %s dur %s: p err %.2f %%\n", res, dur, 100 * r.pressureError());
        }
}
