// The paper's dam break, run with either neighbour grid and any thread count.
#include <doctest/doctest.h>

#include <omp.h>

#include <cstring>
#include <string>
#include <vector>

#include "Simulation.h"
#include "SceneLoader.h"

using namespace sph;

namespace {

std::vector<glm::vec3> runDamBreak(const char* grid, int threads, int frames, sph::script::Overrides extra = {}) {
    sph::script::Overrides sets{{"particles", "3000"}, {"grid", grid}, {"threads", std::to_string(threads)}};
    sets.insert(sets.end(), extra.begin(), extra.end());
    app::Simulation sim(std::string(SPHSIM_SOURCE_DIR) + "/scripts/dam_break.lua", sets);
    for (int f = 0; f < frames; ++f) {
        const FrameStats s = sim.advanceFrame();
        REQUIRE_FALSE(sim.divergence(s));
    }
    const ParticleSet& p = sim.solver().particles();
    std::vector<glm::vec3> byId(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) byId[p.id[i]] = p.position[i];
    return byId;
}

}  // namespace

TEST_CASE("the dam break gives the same particles with the hash grid and the sorted grid") {
    // 24 frames: the gate is lifting and the fluid is flowing out.
    const auto hash = runDamBreak("hash", 0, 24), sorted = runDamBreak("sorted", 0, 24);
    const auto start = runDamBreak("sorted", 0, 0);
    REQUIRE(hash.size() == sorted.size());
    double moved = 0.0;
    for (std::size_t i = 0; i < start.size(); ++i) moved = std::max(moved, static_cast<double>(glm::length(sorted[i] - start[i])));
    CHECK(moved > 0.1);  // the comparison is of a flow, not of particles at rest
    double worst = 0.0, mean = 0.0;
    for (std::size_t i = 0; i < hash.size(); ++i) {
        const double d = glm::length(hash[i] - sorted[i]);
        worst = std::max(worst, d);
        mean += d;
    }
    mean /= static_cast<double>(hash.size());
    // The grids visit neighbours in different orders, so float sums round differently; the
    // difference stays at rounding level (spacing is 0.1 m).
    CHECK(mean < 1e-4);
    CHECK(worst < 1e-2);
}

TEST_CASE("the dam break is bit-identical for 1, 2 and 3 threads with either grid") {
    for (const char* grid : {"sorted", "hash"}) {
        CAPTURE(grid);
        const auto one = runDamBreak(grid, 1, 12), two = runDamBreak(grid, 2, 12), three = runDamBreak(grid, 3, 12);
        CHECK(std::memcmp(one.data(), two.data(), one.size() * sizeof(glm::vec3)) == 0);
        CHECK(std::memcmp(one.data(), three.data(), one.size() * sizeof(glm::vec3)) == 0);
    }
    omp_set_num_threads(omp_get_num_procs());
}

TEST_CASE("DFSPH and the stabilised WCSPH are bit-identical for 1, 2 and 3 threads") {
    const std::vector<std::pair<const char*, sph::script::Overrides>> solvers = {
        {"dfsph", {{"solver", "dfsph"}}},
        {"dfsph images renormalised", {{"solver", "dfsph"}, {"dfsph_walls", "images"}, {"dfsph_renormalise", "true"}}},
        {"wcsph continuity", {{"density", "continuity"}, {"artificial_viscosity", "0.05"}}},
    };
    for (const auto& [name, sets] : solvers) {
        CAPTURE(name);
        const auto one = runDamBreak("sorted", 1, 8, sets), two = runDamBreak("sorted", 2, 8, sets),
                   three = runDamBreak("sorted", 3, 8, sets);
        CHECK(std::memcmp(one.data(), two.data(), one.size() * sizeof(glm::vec3)) == 0);
        CHECK(std::memcmp(one.data(), three.data(), one.size() * sizeof(glm::vec3)) == 0);
    }
    omp_set_num_threads(omp_get_num_procs());
}

TEST_CASE("sweeping the viscosity to the top of its range on the paper's dam break never blows it up") {
    // The viscous limit dt <= C_nu h^2 / nu keeps a thick fluid stable: it slows, it does not
    // explode. Each viscosity runs from the same start for a few frames.
    for (const char* nu : {"0", "0.5", "6.4", "100"}) {
        CAPTURE(nu);
        app::Simulation sim(std::string(SPHSIM_SOURCE_DIR) + "/scripts/dam_break.lua",
                            {{"particles", "800"}, {"viscosity", nu}, {"threads", "2"}});
        double vmax = 0.0;
        for (int f = 0; f < 6; ++f) {
            const FrameStats s = sim.advanceFrame();
            INFO(sim.divergence(s).value_or("ok"));
            REQUIRE_FALSE(sim.divergence(s));
            vmax = std::max(vmax, s.last.maxSpeed);
            if (std::string(nu) != "0") CHECK(s.last.dtViscous >= s.last.dt * 0.999);
        }
        // A free fall over 6 frames of 1/120 s reaches 0.49 m/s; a blow-up is far faster.
        CHECK(vmax < 2.0);
    }
}
