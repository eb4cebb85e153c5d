// The scene files shipped in scripts/ load, and the dam break scales with its particle count.
#include <doctest/doctest.h>

#include <cmath>

#include "SceneLoader.h"

using namespace sph::script;

namespace {

const std::string kScripts = std::string(SPHSIM_SOURCE_DIR) + "/scripts/";

glm::vec3 size(const sph::FluidBlock& b) { return b.max - b.min; }

}  // namespace

TEST_CASE("dam_break.lua: the paper's particle counts at a spacing of about h/2") {
    for (long long n : {20000LL, 48958LL, 98958LL, 210504LL}) {
        CAPTURE(n);
        const LoadedScene s = loadScene(kScripts + "dam_break.lua", {{"particles", std::to_string(n)}});
        const sph::SceneDesc& d = s.desc;
        CHECK(d.name == "dam_break");
        CHECK(d.params.smoothingRadius == doctest::Approx(0.2));
        REQUIRE(d.fluids.size() == 1);
        CHECK(d.fluids[0].count == n);
        const glm::vec3 e = size(d.fluids[0]);
        const double spacing = std::cbrt(double(e.x) * e.y * e.z / double(n));
        CHECK(spacing == doctest::Approx(0.1).epsilon(0.01));
        CHECK(e.y == doctest::Approx(1.2));  // a fixed height: the paper's soft fluid is crushed in tall columns
        CHECK(e.z / e.x == doctest::Approx(2.0));
        CHECK(d.planes.size() == 6);

        REQUIRE(d.obstacles.size() == 3);
        const sph::ObstacleDesc& gate = d.obstacles[1];
        CHECK(gate.name == "gate");
        // The panels stand side by side along z, beyond the column's face, across the tank.
        CHECK(d.obstacles[0].position.x - d.obstacles[0].halfExtents.x > d.fluids[0].max.x);
        CHECK(d.obstacles[0].position.z < gate.position.z);
        CHECK(gate.position.z < d.obstacles[2].position.z);
        CHECK(d.obstacles[2].position.z + d.obstacles[2].halfExtents.z == doctest::Approx(e.z));
        CHECK(2 * gate.halfExtents.x >= 2 * 0.1f);  // a few spacings thick
        CHECK_FALSE(d.obstacles[0].motion);
        CHECK_FALSE(d.obstacles[2].motion);

        // The middle panel waits, then lifts upward at a few m/s.
        REQUIRE(gate.motion);
        CHECK(gate.motion(0.0).position == glm::vec3(0.0f));  // a displacement
        const sph::ObstaclePose lifting = gate.motion(0.2);
        CHECK(lifting.position.y > 0.0f);
        CHECK(lifting.velocity.y >= 2.0f);
        CHECK(lifting.velocity.y <= 3.0f);
        CHECK(gate.motion(100.0).velocity.y == 0.0f);  // stopped once clear
    }
}

TEST_CASE("still_water.lua loads") {
    const LoadedScene s = loadScene(kScripts + "examples/still_water.lua");
    CHECK(s.desc.name == "still_water");
    CHECK(s.desc.fluids.size() == 1);
    CHECK(s.desc.fluids[0].count == 8000);
    CHECK(s.desc.obstacles.empty());
    CHECK(s.desc.planes.size() == 6);
}

TEST_CASE("marin_dam_break.lua: the wave gauges read the water on their line, their wetted lengths beside") {
    auto gauges = [](const LoadedScene& s, const std::string& suffix) {
        std::vector<const sph::ProbeDesc*> out;
        for (const sph::ProbeDesc& p : s.desc.probes)
            if (p.kind == sph::ProbeKind::Height && p.name.size() == 2 + suffix.size() &&
                p.name.compare(2, std::string::npos, suffix) == 0)
                out.push_back(&p);
        return out;
    };
    const LoadedScene plain = loadScene(kScripts + "validation/marin_dam_break.lua");
    const LoadedScene set = loadScene(kScripts + "validation/marin_dam_break.lua", {{"gauge_wet_fraction", "0.3"}});
    REQUIRE(gauges(plain, "").size() == 4);
    REQUIRE(gauges(plain, "_wetted").size() == 4);
    REQUIRE(gauges(plain, "_surface").size() == 4);
    for (const sph::ProbeDesc* p : gauges(plain, "")) {
        CHECK(p->volume);
        CHECK_FALSE(p->wetted);
    }
    for (const sph::ProbeDesc* p : gauges(plain, "_wetted")) {
        CHECK(p->wetted);
        CHECK(p->wetFraction == 0.5);
    }
    for (const sph::ProbeDesc* p : gauges(set, "_wetted")) CHECK(p->wetFraction == doctest::Approx(0.3));
    CHECK_THROWS(loadScene(kScripts + "validation/marin_dam_break.lua", {{"gauge_wet_fraction", "0.99"}}));
}
