// Scenes that load: the SceneDesc they produce.
#include <doctest/doctest.h>

#include <cmath>

#include "SceneLoader.h"
#include "TestUtil.h"

using namespace sph::script;

namespace {

const char* kFullScene = R"(
local N = param("particles", 1000, { min = 10, max = 100000, description = "fluid particle count" })
local lift = param("lift_speed", 2.5)
scene {
  name = "full",
  preset = "paper",
  params = { viscosity = 0.05, grid = "hash", gravity = {0, -5, 0}, use_viscosity = false },
  domain = { min = {0, 0, 0}, max = {6, 4, 3} },
  planes = { plane { normal = {2, 0, 0}, point = {0.5, 0, 0} } },
  fluid = {
    block { min = {0, 0, 0}, max = {1, 1, 1}, count = N },
    block { min = {2, 0, 0}, max = {3, 1, 1}, spacing = 0.1, velocity = {1, 0, 0} },
  },
  obstacles = {
    box { name = "gate", min = {1, 0, 0}, max = {1.2, 2, 3}, spacing = 0.05,
          motion = function(t)
            local y = math.max(0, t - 0.1) * lift
            return {0, y, 0}, {0, t > 0.1 and lift or 0, 0}
          end },
    box { name = "post", min = {4, 0, 1}, max = {4.2, 1, 1.2},
          motion = function(t) return {t, 0, 0} end },
    box { min = {5, 0, 0}, max = {5.1, 0.1, 0.1} },
  },
  render = { camera = { eye = {3, 2, 8}, target = {3, 1, 1.5}, up = {0, 1, 0}, fov = 50 },
             color_by = "density", color_range = {0, 5}, point_radius = 0.04,
             color_ranges = { pressure = {-1, 100} },
             width = 640, height = 480, background = {0.1, 0.2, 0.3},
             show_obstacles = false, show_planes = true },
  output = { fps = 60, frames = 300 },
}
)";

}  // namespace

TEST_CASE("a full scene gives the expected SceneDesc") {
    const LoadedScene s = loadSceneFromString(kFullScene, "full.lua");
    const sph::SceneDesc& d = s.desc;
    CHECK(d.name == "full");
    CHECK(d.file == "full.lua");

    CHECK(d.params.viscosity == doctest::Approx(0.05));
    CHECK(d.params.gridKind() == sph::GridKind::Hash);
    CHECK(d.params.gravityY == doctest::Approx(-5.0));
    CHECK(d.params.gravityX == 0.0);
    CHECK(d.params.useViscosity == 0);
    CHECK(d.params.smoothingRadius == doctest::Approx(0.2));  // the paper preset

    REQUIRE(d.planes.size() == 7);
    CHECK(d.planes[0].normal == glm::vec3(1, 0, 0));
    CHECK(d.planes[0].offset == 0.0f);
    CHECK(d.planes[1].normal == glm::vec3(-1, 0, 0));
    CHECK(d.planes[1].offset == -6.0f);
    CHECK(d.planes[6].normal == glm::vec3(1, 0, 0));  // normalised
    CHECK(d.planes[6].offset == doctest::Approx(0.5));

    REQUIRE(d.fluids.size() == 2);
    CHECK(d.fluids[0].count == 1000);
    CHECK(d.fluids[0].spacing == 0.0);
    CHECK(d.fluids[0].max == glm::vec3(1, 1, 1));
    CHECK(d.fluids[0].line == 11);
    CHECK(d.fluids[1].count == 0);
    CHECK(d.fluids[1].spacing == doctest::Approx(0.1));
    CHECK(d.fluids[1].velocity == glm::vec3(1, 0, 0));
    CHECK(d.fluids[1].line == 12);

    REQUIRE(d.obstacles.size() == 3);
    const sph::ObstacleDesc& gate = d.obstacles[0];
    CHECK(gate.name == "gate");
    CHECK(gate.line == 15);
    CHECK(gate.halfExtents.x == doctest::Approx(0.1));
    CHECK(gate.halfExtents.y == doctest::Approx(1.0));
    CHECK(gate.halfExtents.z == doctest::Approx(1.5));
    CHECK(gate.position.x == doctest::Approx(1.1));
    CHECK(gate.spacing == doctest::Approx(0.05));
    REQUIRE(gate.motion);
    // Motions give the displacement from the declared position (the solver adds the centre).
    const sph::ObstaclePose early = gate.motion(0.05);
    CHECK(early.position.y == doctest::Approx(0.0));
    CHECK(early.hasVelocity);
    CHECK(early.velocity.y == 0.0f);
    const sph::ObstaclePose late = gate.motion(0.5);
    CHECK(late.position.x == doctest::Approx(0.0));
    CHECK(late.position.y == doctest::Approx(0.4 * 2.5));
    CHECK(late.velocity.y == doctest::Approx(2.5));

    const sph::ObstaclePose post = d.obstacles[1].motion(0.25);
    CHECK(post.position.x == doctest::Approx(0.25));
    CHECK_FALSE(post.hasVelocity);
    CHECK(d.obstacles[2].name == "box3");
    CHECK_FALSE(d.obstacles[2].motion);
    CHECK(d.obstacles[2].spacing == 0.0);

    const sph::RenderOptions& r = s.render;
    CHECK(r.camera.eye == glm::vec3(3, 2, 8));
    CHECK(r.camera.fovDegrees == 50.0f);
    CHECK(r.colorBy == sph::ColorBy::Density);
    CHECK(r.mode == sph::RenderMode::Points);  // the default
    // color_range is the color_by mode's; color_ranges sets others; the rest stay automatic.
    CHECK(r.range(sph::ColorBy::Density).min == 0.0f);
    CHECK(r.range(sph::ColorBy::Density).max == 5.0f);
    CHECK(r.range(sph::ColorBy::Pressure).min == -1.0f);
    CHECK(r.range(sph::ColorBy::Pressure).max == 100.0f);
    CHECK(r.range(sph::ColorBy::Speed).automatic());
    CHECK(r.range(sph::ColorBy::Vorticity).automatic());
    CHECK(r.pointRadius == doctest::Approx(0.04));
    CHECK(r.width == 640);
    CHECK(r.height == 480);
    CHECK(r.background.z == doctest::Approx(0.3));
    CHECK_FALSE(r.showObstacles);
    CHECK(r.showPlanes);
    CHECK(d.output.fps == 60.0);
    CHECK(d.output.frames == 300);

    REQUIRE(d.sceneParams.size() == 2);
    CHECK(d.sceneParams[0].name == "particles");
    CHECK(d.sceneParams[0].value == 1000.0);
    CHECK(d.sceneParams[0].minValue == 10.0);
    CHECK(d.sceneParams[0].maxValue == 100000.0);
    CHECK(d.sceneParams[0].description == "fluid particle count");
    CHECK(std::isinf(d.sceneParams[1].maxValue));
}

TEST_CASE("defaults: a minimal scene") {
    const LoadedScene s = loadSceneFromString(
        "scene { fluid = block { min = {0,0,0}, max = {1,1,1}, spacing = 0.1 } }", "dir/minimal.lua");
    CHECK(s.desc.name == "minimal");  // from the file name
    CHECK(s.desc.fluids.size() == 1);
    CHECK(s.desc.planes.empty());
    CHECK(s.desc.output.frames == sph::OutputOptions{}.frames);
    CHECK(s.render.width == 1280);
    CHECK(s.desc.params.smoothingRadius == doctest::Approx(0.2));
    CHECK(s.files.empty());
}

TEST_CASE("the water preset takes the spacing from the scene or its first block") {
    const auto given = loadSceneFromString(
        R"(scene { preset = "water", spacing = 0.02, expected_speed = 3,
                   fluid = { block { min = {0,0,0}, max = {1,1,1}, spacing = 0.05 } } })",
        "w.lua");
    CHECK(given.desc.params.smoothingRadius == doctest::Approx(0.04));
    CHECK(given.desc.params.restDensity == doctest::Approx(1000));
    CHECK(given.desc.params.soundSpeed == doctest::Approx(30));
    const auto derived = loadSceneFromString(
        R"(scene { preset = "water", fluid = { block { min = {0,0,0}, max = {1,1,1}, spacing = 0.05 } } })",
        "w.lua");
    CHECK(derived.desc.params.smoothingRadius == doctest::Approx(0.1));
}

TEST_CASE("--set: scene parameters and solver parameters, the command line wins") {
    const char* src = R"(
local N = param("particles", 1000, { min = 10, max = 100000 })
local s = param("size", 1.5)
scene { params = { viscosity = 0.05 },
        fluid = { block { min = {0,0,0}, max = {s,1,1}, count = N } } }
)";
    const LoadedScene s = loadSceneFromString(
        src, "t.lua", {{"particles", "5000"}, {"viscosity", "0.3"}, {"grid", "hash"}, {"size", "2"}, {"particles", "4000"}});
    CHECK(s.desc.fluids[0].count == 4000);  // the last --set of a name wins
    CHECK(s.desc.fluids[0].max.x == 2.0f);
    CHECK(s.desc.sceneParams[0].value == 4000.0);
    CHECK(s.desc.params.viscosity == doctest::Approx(0.3));
    CHECK(s.desc.params.gridKind() == sph::GridKind::Hash);
    REQUIRE(s.overrides.size() == 4);
    CHECK(s.overrides[0].name == "particles");
    CHECK(s.overrides[0].value == "4000");
    CHECK(s.overrides[0].target == OverrideUse::Target::SceneParam);
    CHECK(s.overrides[1].target == OverrideUse::Target::SolverParam);
}

TEST_CASE("param() returns integers for whole numbers") {
    const LoadedScene s = loadSceneFromString(R"(
local N = param("n", 3)
assert(math.type(N) == "integer")
local x = param("x", 0.5)
assert(math.type(x) == "float")
scene { name = string.format("n%d", N) })", "t.lua", {{"n", "7"}});
    CHECK(s.desc.name == "n7");
}

TEST_CASE("loadScene reads a file and records it") {
    test::TempDir dir;
    const std::string path = dir.write("s.lua", "scene { name = 'from_file' }\n");
    const LoadedScene s = loadScene(path);
    CHECK(s.desc.name == "from_file");
    CHECK(s.desc.file == path);
    REQUIRE(s.files.size() == 1);
    CHECK(s.files[0] == path);
}
