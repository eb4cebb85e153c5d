// The two pressure solvers on the validation scenes: water at water's viscosity stays coherent
// (the low-viscosity hard case), DFSPH holds a hydrostatic column at its density tolerance with
// the right floor pressure.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "AppTestUtil.h"
#include "ValidationRuns.h"

using namespace sph::app;

namespace {

std::string validationScene(const char* name) { return (apptest::sourceDir() / "scripts/validation" / name).string(); }

void checkCoherentSurge(const DamBreakResult& r, const char* solver, double sprayLimit) {
    INFO(solver, ": front RMS ", r.frontFit.rms, " a, spray ", 100.0 * r.maxIsolatedFraction, " %, max speed ",
         r.maxSpeed, " m/s, ", r.cost.failure);
    REQUIRE(r.cost.failure.empty());
    const double ritter = 2.0 * std::sqrt(9.81 * 2.0 * r.columnWidth);
    CHECK(r.maxIsolatedFraction <= sprayLimit);
    CHECK(r.maxSpeed < 1.5 * ritter);
    CHECK(r.frontFit.rms <= 0.05);
}

}  // namespace

TEST_CASE("the Martin & Moyce surge at water's viscosity stays coherent with the stabilised WCSPH") {
    // Res 24: at 16 the front error of this solver sits at the limit (0.048-0.059 a, depending on
    // the Courant factor); at 24 it is 0.045 a, and the run goes to the end (no divergence).
    const DamBreakResult r = runDamBreak(validationScene("dam_break_martin_moyce.lua"),
                                         {{"resolution", "24"}, {"kinematic_viscosity", "1e-6"}, {"viscosity_alpha", "0"},
                                          {"summation_density", "0"}, {"monaghan_alpha", "0.1"}});
    checkCoherentSurge(r, "wcsph", 0.01);
}

TEST_CASE("the Martin & Moyce surge at water's viscosity stays coherent with DFSPH") {
    const DamBreakResult r = runDamBreak(validationScene("dam_break_martin_moyce.lua"),
                                         {{"resolution", "16"}, {"kinematic_viscosity", "1e-6"}, {"viscosity_alpha", "0"},
                                          {"pressure_solver", "1"}});
    checkCoherentSurge(r, "dfsph", 0.01);
    CHECK(r.cost.iterationsPerStep() >= 2.0);  // the solves ran
    CHECK(r.densityErrorMean < 0.002);
}

TEST_CASE("DFSPH holds a hydrostatic column at its density tolerance, with its weight on the floor") {
    // The scene's warm start of 0.5 keeps the column from bouncing on the floor. The floor
    // pressure averaged over the last 1.2 s reads +4 to +6 % (the column still breathes by a few
    // percent, and the last bits of the sums move it: +3.9 % before the solves kept their pair
    // gradients, +5.7 % since); with the solids as a continuum share pushing with k_i alone it
    // read +70 to +150 %. With the ghosts carrying the hydrostatic gradient (wall_hydrostatic)
    // it reads +1.3 to +1.6 %.
    for (const char* wallHydrostatic : {"false", "true"}) {
        const TankResult r = runTank(validationScene("hydrostatic_tank.lua"),
                                     {{"pressure_solver", "1"}, {"resolution", "12"}, {"duration", "3.0"}, {"viscosity_alpha", "0"},
                                      {"kinematic_viscosity", "0.01"}, {"wall_hydrostatic", wallHydrostatic}});
        INFO("wall_hydrostatic ", wallHydrostatic, ": floor pressure error ", 100.0 * r.pressureError(),
             " %, mean density error ", 100.0 * r.densityErrorMean, " %, ", r.cost.failure);
        REQUIRE(r.cost.failure.empty());
        CHECK(r.densityErrorMean <= 0.0005);
        CHECK(std::abs(r.pressureError()) < (std::string(wallHydrostatic) == "true" ? 0.03 : 0.15));
        CHECK(std::abs(r.depthError()) < 0.05);
    }
}

TEST_CASE("the stabilised WCSPH rests on the floor with its hydrostatic pressure when the walls carry the gradient") {
    // The continuity density's pressure is smooth at rest, and a particle at a wall feels only its
    // fluid neighbours' part of the gradient: the pressure must grow faster than rho g near the
    // floor for the column to rest (+7.7 % there at res 20). With wall_hydrostatic the mirrored
    // fluid carries the rest: +0.7 %.
    const sph::script::Overrides common{{"threads", "1"}, {"summation_density", "0"}, {"monaghan_alpha", "0.1"}};
    auto floorError = [&](const char* wallHydrostatic) {
        sph::script::Overrides sets = common;
        sets.push_back({"wall_hydrostatic", wallHydrostatic});
        const TankResult r = runTank(validationScene("hydrostatic_tank.lua"), sets);
        INFO("wall_hydrostatic ", wallHydrostatic, ": floor pressure error ", 100.0 * r.pressureError(), " %, ", r.cost.failure);
        REQUIRE(r.cost.failure.empty());
        return r.pressureError();
    };
    CHECK(std::abs(floorError("true")) < 0.01);
    CHECK(floorError("false") > 0.04);
}
