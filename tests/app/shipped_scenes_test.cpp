// Every scene shipped in scripts/ runs a few frames with its own defaults: the solver settings
// are the presets' and the program's choices, none the scene's, so each must hold as it ships.
#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "AppTestUtil.h"
#include "Simulation.h"

using namespace sph::app;

namespace {

std::vector<std::string> shippedScenes() {
    std::vector<std::string> out;
    for (const auto& e : apptest::fs::recursive_directory_iterator(apptest::sourceDir() / "scripts"))
        if (e.is_regular_file() && e.path().extension() == ".lua") out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace

TEST_CASE("every shipped scene runs a few frames with its defaults: no NaN, nothing escapes, the density holds") {
    const std::vector<std::string> scenes = shippedScenes();
    REQUIRE(scenes.size() >= 10);
    for (const std::string& path : scenes) {
        CAPTURE(path);
        Simulation sim(path, {{"threads", "2"}});
        const sph::SceneDesc& d = sim.scene();
        // No solver setting in a shipped scene but the physics: gravity and the viscosity, and
        // the bench's WCSPH rows' own solver and speed of sound.
        for (const std::string& name : d.setParams) {
            CAPTURE(name);
            CHECK((name.rfind("gravity_", 0) == 0 || name == "viscosity" || name == "threads"));
        }
        CHECK_FALSE(sim.plan().model.empty());
        const bool water = d.preset == "water";
        double densityMax = 0.0, densityMean = 0.0;
        for (int f = 0; f < 2; ++f) {
            const sph::FrameStats st = sim.advanceFrame();
            REQUIRE_FALSE(sim.divergence(st));
            CHECK(st.last.nanCount == 0);
            CHECK(st.last.escaped == 0);
            densityMax = std::max(densityMax, st.densityErrorMaxOverFrame);
            densityMean = std::max(densityMean, st.last.densityErrorMean);
        }
        MESSAGE(path, ": ", sim.solver().fluidCount(), " particles, density error max ", 100.0 * densityMax,
                " %, mean ", 100.0 * densityMean, " %");
        // Water: 0.5 % on average, and no particle compressed by half (the paddle, spun up
        // against its mirrored shapes, reads 42 % at one particle); the paper's soft fluid
        // (K = 20) compresses under its own weight.
        CHECK(densityMax < 0.5);
        CHECK(densityMean < (water ? 0.005 : 0.1));
    }
}
