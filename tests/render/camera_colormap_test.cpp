// The camera's and the colour map's arithmetic, without GL.
#include <doctest/doctest.h>

#include <glm/gtc/epsilon.hpp>

#include "Camera.h"
#include "ColorMap.h"

using namespace sph::render;

namespace {

bool same(const glm::vec3& a, const glm::vec3& b, float eps = 1e-4f) {
    return glm::all(glm::epsilonEqual(a, b, eps));
}

float luminance(const glm::vec3& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

}  // namespace

TEST_CASE("camera reproduces the scene's eye and looks at the target") {
    sph::CameraDesc d;
    d.eye = {3.0f, 2.0f, 6.0f};
    d.target = {0.5f, 0.25f, 0.0f};
    const Camera camera(d);
    CHECK(same(camera.eye(), d.eye));
    CHECK(camera.distance() == doctest::Approx(glm::length(d.eye - d.target)));
    const glm::vec4 t = camera.view() * glm::vec4(d.target, 1.0f);
    CHECK(t.x == doctest::Approx(0.0f).epsilon(1e-5));
    CHECK(t.y == doctest::Approx(0.0f).epsilon(1e-5));
    CHECK(t.z < 0.0f);  // in front of the camera
    CHECK(same(Camera(camera.desc()).eye(), d.eye));

    sph::CameraDesc zUp;
    zUp.eye = {4.0f, -3.0f, 2.0f};
    zUp.up = {0.0f, 0.0f, 1.0f};
    CHECK(same(Camera(zUp).eye(), zUp.eye));
}

TEST_CASE("orbit, pan and zoom") {
    Camera camera(sph::CameraDesc{});
    const float d = camera.distance();
    camera.orbit(0.7f, 0.3f);
    CHECK(glm::distance(camera.eye(), camera.target()) == doctest::Approx(d));
    camera.orbit(0.0f, 10.0f);  // clamped short of the pole
    CHECK(camera.pitch() < glm::radians(90.0f));

    camera.zoom(0.5f);
    CHECK(camera.distance() == doctest::Approx(d * 0.5f));

    Camera panned(sph::CameraDesc{});
    const glm::vec3 before = panned.target();
    const glm::vec3 eyeBefore = panned.eye();
    panned.pan(100.0f, 0.0f, 720);
    const glm::vec3 moved = panned.target() - before;
    CHECK(glm::length(moved) > 0.0f);
    CHECK(same(panned.eye() - eyeBefore, moved));  // eye and target move together
    // Dragging right moves the camera left, so the target appears where the mouse went.
    const glm::vec3 right = glm::normalize(glm::cross(before - eyeBefore, glm::vec3(0, 1, 0)));
    CHECK(glm::dot(moved, right) < 0.0f);
}

TEST_CASE("viridis runs from purple to yellow with rising lightness") {
    CHECK(same(colormap::viridis(0.0f), glm::vec3(68, 1, 84) / 255.0f));
    CHECK(same(colormap::viridis(1.0f), glm::vec3(253, 231, 37) / 255.0f));
    CHECK(same(colormap::viridis(-3.0f), colormap::viridis(0.0f)));
    CHECK(same(colormap::viridis(7.0f), colormap::viridis(1.0f)));
    float last = -1.0f;
    for (int i = 0; i <= 100; ++i) {
        const float l = luminance(colormap::viridis(i / 100.0f));
        CHECK(l > last);
        last = l;
    }
    const auto table = colormap::viridisRgba(256);
    REQUIRE(table.size() == 256u * 4u);
    CHECK(table[0] == 68);
    CHECK(table[255 * 4 + 0] == 253);
    CHECK(table[255 * 4 + 3] == 255);
}
