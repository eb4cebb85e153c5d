// Framing: the scene's camera moved along its line of sight for a view of another shape.
#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "Camera.h"

using sph::render::Camera;

namespace {

// The largest |x| and |y| in normalised device coordinates over the box's corners.
glm::vec2 extent(const Camera& c, float aspect, glm::vec3 lo, glm::vec3 hi) {
    const glm::mat4 m = c.projection(aspect) * c.view();
    glm::vec2 e(0.0f);
    for (int k = 0; k < 8; ++k) {
        const glm::vec4 p = m * glm::vec4((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z, 1.0f);
        e = glm::max(e, glm::abs(glm::vec2(p) / p.w));
    }
    return e;
}

}  // namespace

TEST_CASE("fitDistance puts the box's outermost corner on the edge of the view") {
    sph::CameraDesc d;
    d.eye = {3, 3, 8};
    d.target = {3, 0.5f, 1};
    const glm::vec3 lo(0, 0, 0), hi(6, 2, 3);
    Camera c(d);
    for (float aspect : {0.5f, 1.0f, 16.0f / 9.0f, 3.0f}) {
        c.setDistance(sph::render::fitDistance(c, lo, hi, aspect));
        const glm::vec2 e = extent(c, aspect, lo, hi);
        CHECK(std::max(e.x, e.y) == doctest::Approx(1.0).epsilon(0.01));
    }
}

TEST_CASE("reframed: a narrower view moves the camera back so what the scene's image showed still shows") {
    sph::CameraDesc d;
    d.eye = {3, 3, 8};
    d.target = {3, 0.5f, 1};
    // A long, tall box: at 16:9 its height decides the fit, so a narrower view needs more
    // distance for its width although the overall fit hardly changes.
    const glm::vec3 lo(0, 0, 0), hi(6, 3.6f, 3);
    const float scene = 16.0f / 9.0f;
    Camera framed(d);
    framed.setDistance(sph::render::fitDistance(framed, lo, hi, scene));  // the box just fits the scene's image
    const Camera narrow = sph::render::reframed(framed, scene, scene, 1.2f, lo, hi);
    CHECK(narrow.distance() > framed.distance());
    const glm::vec2 e = extent(narrow, 1.2f, lo, hi);
    CHECK(e.x <= 1.0f + 1e-3f);  // the whole width still shows
    CHECK(e.y <= 1.0f + 1e-3f);
    // The width takes the same share of the view as in the scene's image: no farther than needed.
    CHECK(e.x == doctest::Approx(extent(framed, scene, lo, hi).x).epsilon(0.02));
    CHECK(narrow.target() == framed.target());
    CHECK(narrow.yaw() == framed.yaw());
    // Back to the scene's shape: the scene's distance again; wider still: no closer than that.
    CHECK(sph::render::reframed(narrow, scene, 1.2f, scene, lo, hi).distance() == doctest::Approx(framed.distance()));
    CHECK(sph::render::reframed(framed, scene, scene, 3.0f, lo, hi).distance() == doctest::Approx(framed.distance()));
}
