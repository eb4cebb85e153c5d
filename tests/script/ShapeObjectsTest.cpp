// Shaped obstacles in scene files: sphere, capsule, cylinder, oriented_box and mesh objects,
// their rotations, and motions that turn.
#include <doctest/doctest.h>

#include <cmath>

#include "SceneLoader.h"
#include "TestUtil.h"
#include "shapes/AnalyticShapes.h"
#include "shapes/MeshShape.h"
#include "shapes/Motion.h"

using namespace sph::script;
using sph::script::test::TempDir;

namespace {

std::string scene(const std::string& obstacles, const std::string& extra = "") {
    return "scene { preset = 'water', spacing = 0.02, domain = { min = {0, 0, 0}, max = {1, 1, 1} },\n"
           "  fluid = { block { min = {0, 0, 0}, max = {0.2, 0.2, 0.2}, spacing = 0.02 } },\n" + extra +
           "  obstacles = {\n" + obstacles + "\n} }\n";
}

const std::string kMeshDir = std::string(SPHSIM_SOURCE_DIR) + "/assets/meshes";

}  // namespace

TEST_CASE("shape objects give shaped obstacles, boxes of particles first") {
    const auto loaded = loadSceneFromString(scene(R"(
    sphere { name = "ball", position = {0.5, 0.3, 0.5}, radius = 0.1 },
    box { name = "gate", min = {0.1, 0, 0}, max = {0.2, 0.5, 1} },
    capsule { position = {0.2, 0.5, 0.5}, radius = 0.05, length = 0.3, axis = {1, 0, 0} },
    cylinder { name = "pier", position = {0.7, 0.5, 0.5}, radius = 0.05, length = 1 },
    oriented_box { name = "paddle", position = {0.5, 0.5, 0.5}, size = {0.4, 0.3, 0.02},
                   rotation = { axis = {0, 1, 0}, angle = math.pi / 2 } },
    )"), "test.lua");
    const auto& o = loaded.desc.obstacles;
    REQUIRE(o.size() == 5);
    CHECK(o[0].name == "gate");
    CHECK(!o[0].shape);
    CHECK(o[1].name == "ball");
    CHECK(o[1].kind == "sphere");
    CHECK(o[1].shape->volume() == doctest::Approx(4.0 / 3.0 * M_PI * 1e-3));
    CHECK(o[2].name == "capsule3");
    // The capsule lies along x: the end of its segment (0.15 from the centre) plus the radius.
    const auto capsule = sph::shapes::contactAt(*o[2].shape, sph::rigidPose(sph::evaluateMotion(o[2], 0.0)),
                                                {0.2f + 0.25f, 0.5f, 0.5f});
    CHECK(capsule.distance == doctest::Approx(0.05).epsilon(1e-4));
    CHECK(o[3].shape->volume() == doctest::Approx(M_PI * 0.0025 * 1.0));
    // The paddle, turned a quarter about y, is thin along world x.
    const auto paddle = sph::shapes::contactAt(*o[4].shape, sph::rigidPose(sph::evaluateMotion(o[4], 0.0)),
                                               {0.6f, 0.5f, 0.5f});
    CHECK(paddle.distance == doctest::Approx(0.09).epsilon(1e-4));
    CHECK(std::abs(paddle.normal.x) == doctest::Approx(1.0));
}

TEST_CASE("a motion may turn a shape, with or without its angular velocity") {
    const auto loaded = loadSceneFromString(scene(R"(
    oriented_box { name = "paddle", position = {0.5, 0.5, 0.5}, size = {0.4, 0.3, 0.02},
      motion = function(t) return { rotation = { axis = {0, 1, 0}, angle = 2 * t } } end },
    oriented_box { name = "given", position = {0.5, 0.5, 0.5}, size = {0.4, 0.3, 0.02},
      motion = function(t) return { position = {t, 0, 0}, velocity = {1, 0, 0},
                                    rotation = { quaternion = {math.cos(t / 2), 0, 0, math.sin(t / 2)} },
                                    angular_velocity = {0, 0, 1} } end },
    )"), "test.lua");
    const auto& o = loaded.desc.obstacles;
    const sph::ObstaclePose p = sph::evaluateMotion(o[0], 0.5);
    CHECK(p.angularVelocity.y == doctest::Approx(2.0).epsilon(1e-3));
    CHECK(glm::angle(p.rotation) == doctest::Approx(1.0).epsilon(1e-4));
    // The tip of the paddle (0.2 out along its local x) moves at 2 * 0.2 m/s.
    const auto rp = sph::rigidPose(p);
    const glm::vec3 tip = rp.toWorld({0.2f, 0.0f, 0.0f});
    CHECK(glm::length(rp.velocityAt(tip)) == doctest::Approx(0.4).epsilon(1e-3));
    const sph::ObstaclePose q = sph::evaluateMotion(o[1], 0.25);
    CHECK(q.position.x == doctest::Approx(0.75));
    CHECK(q.angularVelocity.z == doctest::Approx(1.0));
    CHECK(q.velocity.x == doctest::Approx(1.0));
}

TEST_CASE("shape objects: bad values are errors at their key") {
    auto error = [](const std::string& obstacles) {
        return std::string(test::loadError(scene(obstacles)).what());  // not a pointer into the temporary
    };
    CHECK(std::string(error("sphere { position = {0.5, 0.5, 0.5} }")).find("sphere{} needs 'radius'") != std::string::npos);
    CHECK(std::string(error("sphere { position = {0.5, 0.5, 0.5}, radius = -1 }")).find("'radius' must be") != std::string::npos);
    CHECK(std::string(error("sphere { position = {0.5, 0.5, 0.5}, radius = 1, size = 2 }")).find("unknown key 'size'") != std::string::npos);
    CHECK(std::string(error("oriented_box { position = {0.5, 0.5, 0.5}, size = {1, 0, 1} }")).find("'size'") != std::string::npos);
    CHECK(std::string(error("sphere { position = {0.5, 0.5, 0.5}, radius = 1, rotation = { axis = {0, 0, 0}, angle = 1 } }"))
              .find("'axis' must not be zero") != std::string::npos);
    CHECK(std::string(error("sphere { name = 'a', position = {0.5, 0.5, 0.5}, radius = 1 }, sphere { name = 'a', position = {0, 0, 0}, radius = 1 }"))
              .find("used twice") != std::string::npos);
    CHECK(std::string(error("plane { normal = {0, 1, 0}, point = {0, 0, 0} }")).find("obstacles takes box{...}, sphere{...}") != std::string::npos);
    // Motions: a box of particles cannot turn; a pose table with a typo names it.
    CHECK(std::string(error("box { min = {0.5, 0.5, 0.5}, max = {0.6, 0.6, 0.6}, motion = function(t) return { rotation = { axis = {0, 1, 0}, angle = t } } end }"))
              .find("can only translate") != std::string::npos);
    CHECK(std::string(error("sphere { position = {0.5, 0.5, 0.5}, radius = 1, motion = function(t) return { positon = {0, 0, 0} } end }"))
              .find("unknown key 'positon'") != std::string::npos);
    CHECK(std::string(error("sphere { position = {0.5, 0.5, 0.5}, radius = 1, motion = function(t) return { rotation = { angle = 1 } } end }"))
              .find("'rotation' must be") != std::string::npos);
}

TEST_CASE("mesh objects: files relative to the scene, closed meshes only, grids of h / 4") {
    TempDir dir;
    dir.write("meshes/open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n");
    const std::string path = dir.write("scene.lua", scene(
        "mesh { name = 'hull', file = '" + kMeshDir + "/hull.obj', position = {0.5, 0.5, 0.5}, scale = 0.4 },\n"
        "mesh { name = 'cube', file = '" + kMeshDir + "/box.obj', position = {0.5, 0.5, 0.5}, scale = 0.1, cell = 0.01 },"));
    const auto loaded = loadScene(path);
    const auto* hull = dynamic_cast<const sph::shapes::MeshShape*>(loaded.desc.obstacles[0].shape.get());
    REQUIRE(hull);
    CHECK(hull->cell() == doctest::Approx(0.01));  // h = 2 spacings = 0.04
    CHECK(hull->volume() == doctest::Approx(0.0254553 * 0.064).epsilon(1e-3));
    CHECK(loaded.desc.obstacles[1].shape->volume() == doctest::Approx(1e-3));
    // --set smoothing_radius: the grids follow (the given cell stays).
    const auto finer = loadScene(path, {{"smoothing_radius", "0.03"}});
    CHECK(dynamic_cast<const sph::shapes::MeshShape*>(finer.desc.obstacles[0].shape.get())->cell() == doctest::Approx(0.0075));
    CHECK(dynamic_cast<const sph::shapes::MeshShape*>(finer.desc.obstacles[1].shape.get())->cell() == doctest::Approx(0.01));
    // A reload of the same file reuses the mesh and its grid.
    CHECK(loadScene(path).desc.obstacles[0].shape == loaded.desc.obstacles[0].shape);

    const std::string bad = dir.write("bad.lua", scene("\n\nmesh { file = 'meshes/open.obj', position = {0.5, 0.5, 0.5} },"));
    try {
        loadScene(bad);
        FAIL("an open mesh loaded");
    } catch (const ScriptError& e) {
        CHECK(e.file() == bad);
        CHECK(e.line() == 6);
        CHECK(e.message().find("open.obj: the mesh is not closed") != std::string::npos);
    }
    const std::string missing = dir.write("missing.lua", scene("mesh { file = 'nothing.obj', position = {0.5, 0.5, 0.5} },"));
    CHECK_THROWS_WITH_AS(loadScene(missing), doctest::Contains("nothing.obj: no such mesh file"), ScriptError);
    const std::string notObj = dir.write("notobj.lua", scene("mesh { file = 'scene.lua', position = {0.5, 0.5, 0.5} },"));
    CHECK_THROWS_WITH_AS(loadScene(notObj), doctest::Contains("must be a Wavefront .obj file"), ScriptError);
}
