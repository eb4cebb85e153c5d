// Shaped obstacles drawn as shaded surfaces, in their pose, depth-tested with the particles.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>

#include "ImageWriter.h"
#include "OffscreenContext.h"
#include "ParticleRenderer.h"
#include "RenderTestUtil.h"
#include "shapes/AnalyticShapes.h"
#include "shapes/MeshShape.h"
#include "shapes/TriangleMesh.h"

using namespace sph::render;
using rtest::pixel;

namespace {

constexpr int W = 320, H = 240;

bool background(const rtest::Rgba& p) { return rtest::matches(p, {0.1f, 0.2f, 0.3f}); }
// The solids' sand colour under any shading: red above green above blue.
bool sandy(const rtest::Rgba& p) { return p.r > p.b + 15 && p.g > p.b + 5 && p.r > 40; }
int brightness(const rtest::Rgba& p) { return p.r + p.g + p.b; }

}  // namespace

TEST_CASE("a sphere and a turned box are drawn as shaded surfaces where their poses put them") {
    OffscreenContext ctx(W, H);
    ParticleRenderer renderer(rtest::shaderDir());
    auto s = rtest::snapshot({}, {}, 0.1f);
    const sph::shapes::Sphere sphere(0.8f);
    const sph::shapes::Cuboid plate({1.2f, 0.1f, 0.6f});
    s.solids.push_back({sphere.drawSurface(), {-1.2f, 0.0f, 0.0f}, glm::quat(1, 0, 0, 0)});
    // Turned 90 degrees about z: a tall thin bar on the right.
    s.solids.push_back({plate.drawSurface(), {1.5f, 0.0f, 0.0f}, glm::angleAxis(1.5707963f, glm::vec3(0, 0, 1))});
    auto o = rtest::plainOptions(W, H, 6.0f);
    o.showObstacles = true;
    renderer.upload(s);
    renderer.draw(Camera(o.camera), o, W, H);
    const auto img = ctx.readRgba();
    if (const char* dir = std::getenv("SPHSIM_TEST_IMAGES")) writePng(std::filesystem::path(dir) / "solids.png", W, H, img);
    const Camera cam(o.camera);
    auto at = [&](const glm::vec3& w) {
        const glm::vec2 p = rtest::project(cam, w, W, H);
        return pixel(img, W, static_cast<int>(p.x), static_cast<int>(p.y));
    };
    CHECK(sandy(at({-1.2f, 0.0f, 0.0f})));
    CHECK(background(at({-1.2f, 1.0f, 0.0f})));  // just above the sphere
    // Shaded: the upper-left of the sphere faces the light, its lower-right does not.
    CHECK(brightness(at({-1.2f - 0.4f, 0.4f, 0.0f})) > brightness(at({-1.2f + 0.45f, -0.45f, 0.0f})) + 60);
    // The bar: 0.2 wide, 2.4 tall after the turn.
    CHECK(sandy(at({1.5f, 1.0f, 0.0f})));
    CHECK(sandy(at({1.5f, -1.0f, 0.0f})));
    CHECK(background(at({1.5f + 0.35f, 0.0f, 0.0f})));
    CHECK(background(at({1.5f, 1.4f, 0.0f})));
    // Hidden when obstacles are not shown.
    o.showObstacles = false;
    renderer.draw(Camera(o.camera), o, W, H);
    const auto hidden = ctx.readRgba();
    const glm::vec2 c = rtest::project(cam, {-1.2f, 0.0f, 0.0f}, W, H);
    CHECK(background(pixel(hidden, W, static_cast<int>(c.x), static_cast<int>(c.y))));
}

TEST_CASE("a mesh is drawn with its own triangles, once uploaded, and a particle in front of it shows") {
    OffscreenContext ctx(W, H);
    ParticleRenderer renderer(rtest::shaderDir());
    auto mesh = std::make_shared<const sph::shapes::TriangleMesh>(
        sph::shapes::loadObj(std::filesystem::path(SPHSIM_SOURCE_DIR) / "assets/meshes/star.obj", 3.0f));
    const sph::shapes::MeshShape star(mesh, 0.05f, 0.0f);
    auto s = rtest::snapshot({{0.0f, 0.0f, 0.5f}}, {1.0f}, 0.15f);  // a yellow particle in front
    s.solids.push_back({star.drawSurface(), {0.0f, 0.0f, 0.0f}, glm::quat(1, 0, 0, 0)});
    auto o = rtest::plainOptions(W, H, 6.0f);
    o.showObstacles = true;
    for (int frame = 0; frame < 3; ++frame) {
        renderer.upload(s);
        renderer.draw(Camera(o.camera), o, W, H);
    }
    const auto img = ctx.readRgba();
    if (const char* dir = std::getenv("SPHSIM_TEST_IMAGES")) writePng(std::filesystem::path(dir) / "star.png", W, H, img);
    const Camera cam(o.camera);
    auto at = [&](const glm::vec3& w) {
        const glm::vec2 p = rtest::project(cam, w, W, H);
        return pixel(img, W, static_cast<int>(p.x), static_cast<int>(p.y));
    };
    CHECK(rtest::yellowish(at({0.0f, 0.0f, 0.5f})));
    CHECK(sandy(at({0.0f, 1.2f, 0.15f})));                 // the top point (1.5 out)
    CHECK(background(at({0.0f, -1.2f, 0.15f})));           // between the two lower points
    CHECK(background(at({1.0f, 1.0f, 0.15f})));            // between two points
}
