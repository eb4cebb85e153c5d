// Rendering known snapshots offscreen and checking the image against the camera's projection.
#include <doctest/doctest.h>

#include <glad/gl.h>

#include <cmath>

#include "HeadlessRenderer.h"
#include "OffscreenContext.h"
#include "ParticleRenderer.h"
#include "RenderTestUtil.h"

using namespace sph::render;
using rtest::pixel;

namespace {

constexpr int W = 320, H = 240;

std::vector<std::uint8_t> renderOnce(OffscreenContext& ctx, ParticleRenderer& renderer, const sph::Snapshot& s,
                                     const sph::RenderOptions& o) {
    renderer.upload(s);
    renderer.draw(Camera(o.camera), o, ctx.width(), ctx.height());
    return ctx.readRgba();
}

}  // namespace

TEST_CASE("offscreen context is a 3.3 core profile") {
    OffscreenContext ctx(16, 8);
    GLint major = 0, minor = 0, mask = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
    CHECK(major * 10 + minor >= 33);
    CHECK((mask & GL_CONTEXT_CORE_PROFILE_BIT) != 0);
    CHECK(ctx.description().find("OpenGL") != std::string::npos);

    // readRgba returns the top row first.
    glEnable(GL_SCISSOR_TEST);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glScissor(0, 7, 16, 1);  // GL row 7 is the image's top row
    glClearColor(1, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    const auto img = ctx.readRgba();
    REQUIRE(img.size() == 16u * 8u * 4u);
    CHECK(pixel(img, 16, 3, 0).r == 255);
    CHECK(pixel(img, 16, 3, 7).r == 0);
    CHECK_THROWS_AS(OffscreenContext(0, 10), std::runtime_error);
}

TEST_CASE("particles appear where the camera projects them, background elsewhere") {
    OffscreenContext ctx(W, H);
    ParticleRenderer renderer(rtest::shaderDir());
    const float radius = 0.2f;
    const std::vector<glm::vec3> x = {{-1.0f, 0.0f, 0.0f}, {0.0f, 0.5f, 0.0f}, {1.0f, 0.0f, 0.0f}};
    const auto s = rtest::snapshot(x, {0.0f, 0.5f, 1.0f}, radius);
    const auto o = rtest::plainOptions(W, H);
    const auto img = renderOnce(ctx, renderer, s, o);
    const Camera camera(o.camera);

    for (int i = 0; i < 3; ++i) {
        const glm::vec2 p = rtest::project(camera, x[i], W, H);
        CAPTURE(i);
        CHECK_FALSE(rtest::matches(pixel(img, W, int(p.x), int(p.y)), o.background));
    }
    const auto first = rtest::project(camera, x[0], W, H), last = rtest::project(camera, x[2], W, H);
    CHECK(rtest::purplish(pixel(img, W, int(first.x), int(first.y))));  // scalar 0: start of the map
    CHECK(rtest::yellowish(pixel(img, W, int(last.x), int(last.y))));   // scalar 1: end of the map

    // Everything farther than a radius from every particle is background.
    const float expectedDiameter = 2.0f * radius * camera.projection(float(W) / H)[1][1] * 0.5f * H / 5.0f;
    int wrong = 0;
    for (int y = 0; y < H; ++y)
        for (int xPix = 0; xPix < W; ++xPix) {
            bool nearParticle = false;
            for (const auto& q : x)
                nearParticle |= glm::distance(rtest::project(camera, q, W, H), glm::vec2(xPix + 0.5f, y + 0.5f)) <
                                expectedDiameter * 0.5f + 2.0f;
            if (!nearParticle && !rtest::matches(pixel(img, W, xPix, y), o.background)) ++wrong;
        }
    CHECK(wrong == 0);

    // Sprites have the particle's world size: count the covered pixels across the middle one
    // (raised above the others, so its row crosses no other particle).
    const glm::vec2 c = rtest::project(camera, x[1], W, H);
    int covered = 0;
    for (int xPix = 0; xPix < W; ++xPix)
        if (!rtest::matches(pixel(img, W, xPix, int(c.y)), o.background)) ++covered;
    CHECK(std::abs(covered - expectedDiameter) <= 2.0f);
}

TEST_CASE("obstacle particles are grey unless colouring by kind, and hidden with showObstacles off") {
    OffscreenContext ctx(W, H);
    ParticleRenderer renderer(rtest::shaderDir());
    auto s = rtest::snapshot({{0.0f, 0.0f, 0.0f}}, {1.0f}, 0.4f);
    s.kind = {1};
    auto o = rtest::plainOptions(W, H);
    o.showObstacles = true;
    const glm::vec2 c = rtest::project(Camera(o.camera), {0, 0, 0}, W, H);

    auto img = renderOnce(ctx, renderer, s, o);
    const auto grey = pixel(img, W, int(c.x), int(c.y));
    CHECK(std::abs(grey.r - grey.g) <= 6);
    CHECK(std::abs(grey.g - grey.b) <= 6);
    CHECK_FALSE(rtest::matches(grey, o.background));

    o.colorBy = sph::ColorBy::Kind;
    img = renderOnce(ctx, renderer, s, o);
    const auto kind = pixel(img, W, int(c.x), int(c.y));
    CHECK(kind.r > kind.b + 40);  // the obstacle kind colour is orange

    o.showObstacles = false;
    img = renderOnce(ctx, renderer, s, o);
    CHECK(rtest::matches(pixel(img, W, int(c.x), int(c.y)), o.background));
}

TEST_CASE("a near particle hides a far one in either drawing order") {
    OffscreenContext ctx(W, H);
    ParticleRenderer renderer(rtest::shaderDir());
    const auto o = rtest::plainOptions(W, H);
    const glm::vec2 c = rtest::project(Camera(o.camera), {0, 0, 0}, W, H);
    const glm::vec3 nearX{0.0f, 0.0f, 1.0f}, farX{0.0f, 0.0f, -1.0f};

    auto img = renderOnce(ctx, renderer, rtest::snapshot({nearX, farX}, {0.0f, 1.0f}, 0.3f), o);
    CHECK(rtest::purplish(pixel(img, W, int(c.x), int(c.y))));
    img = renderOnce(ctx, renderer, rtest::snapshot({farX, nearX}, {1.0f, 0.0f}, 0.3f), o);
    CHECK(rtest::purplish(pixel(img, W, int(c.x), int(c.y))));
}

TEST_CASE("overlapping particles intersect as spheres") {
    // B sits behind A's centre plane but close to A's rim, where A's surface curves away:
    // B's front is nearer the camera there. Flat sprites (no gl_FragDepth) would show A.
    OffscreenContext ctx(W, H);
    ParticleRenderer renderer(rtest::shaderDir());
    const float r = 0.5f;
    const glm::vec3 a{0.0f, 0.0f, 0.0f}, b{0.95f * r, 0.0f, -0.3f * r};
    const auto o = rtest::plainOptions(W, H, 10.0f);
    const Camera camera(o.camera);
    const auto img = renderOnce(ctx, renderer, rtest::snapshot({a, b}, {0.0f, 1.0f}, r), o);
    const glm::vec2 pa = rtest::project(camera, a, W, H), pb = rtest::project(camera, b, W, H);
    CHECK(rtest::purplish(pixel(img, W, int(pa.x), int(pa.y))));
    CHECK(rtest::yellowish(pixel(img, W, int(pb.x), int(pb.y))));
}

TEST_CASE("domain and obstacle boxes are drawn when enabled") {
    OffscreenContext ctx(W, H);
    ParticleRenderer renderer(rtest::shaderDir());
    auto s = rtest::snapshot({}, {}, 0.1f);
    s.domainMin = {-1.0f, -1.0f, -1.0f};
    s.domainMax = {1.0f, 1.0f, 1.0f};
    s.obstacles = {{{0.0f, 0.0f, 0.0f}, {0.3f, 0.3f, 0.3f}}};
    auto o = rtest::plainOptions(W, H);

    auto changed = [&](const std::vector<std::uint8_t>& img) {
        int n = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) n += !rtest::matches(pixel(img, W, x, y), o.background);
        return n;
    };
    CHECK(changed(renderOnce(ctx, renderer, s, o)) == 0);
    o.showPlanes = true;
    const int domainOnly = changed(renderOnce(ctx, renderer, s, o));
    CHECK(domainOnly > 0);
    o.showObstacles = true;
    const auto img = renderOnce(ctx, renderer, s, o);
    CHECK(changed(img) > domainOnly);
    // The obstacle's translucent face tints the middle of the image.
    CHECK_FALSE(rtest::matches(pixel(img, W, W / 2, H / 2), o.background));
}

TEST_CASE("probe markers are drawn on top of the particles, and hidden with showProbes off") {
    OffscreenContext ctx(W, H);
    ParticleRenderer renderer(rtest::shaderDir());
    // A vertical marker line through a particle in the middle of the view.
    auto s = rtest::snapshot({{0.0f, 0.0f, 0.0f}}, {0.0f}, 0.4f);
    s.probeLines = {{0.0f, -1.5f, 0.0f}, {0.0f, 1.5f, 0.0f}};
    auto o = rtest::plainOptions(W, H);
    o.showPlanes = false;
    const Camera camera(o.camera);
    const glm::vec3 magenta(1.0f, 0.25f, 0.85f);
    auto markerPixels = [&](const std::vector<std::uint8_t>& img, int y) {
        int n = 0;
        for (int x = 0; x < W; ++x) n += rtest::matches(pixel(img, W, x, y), magenta, 12);
        return n;
    };
    const glm::vec2 centre = rtest::project(camera, {0.0f, 0.0f, 0.0f}, W, H);
    const glm::vec2 above = rtest::project(camera, {0.0f, 1.2f, 0.0f}, W, H);
    o.showProbes = true;
    const auto shown = renderOnce(ctx, renderer, s, o);
    CHECK(markerPixels(shown, int(above.y)) > 0);   // the line over the background
    CHECK(markerPixels(shown, int(centre.y)) > 0);  // and in front of the particle it crosses
    o.showProbes = false;
    const auto hidden = renderOnce(ctx, renderer, s, o);
    CHECK(markerPixels(hidden, int(above.y)) == 0);
    CHECK(markerPixels(hidden, int(centre.y)) == 0);
}

TEST_CASE("headless renderer returns the image, a legend and timings") {
    OffscreenContext ctx(W, H);
    HeadlessRenderer headless(ctx, rtest::shaderDir());
    const auto s = rtest::snapshot({{0.0f, 0.0f, 0.0f}}, {0.5f}, 0.3f);
    const auto o = rtest::plainOptions(W, H);
    FrameTimings t;
    const Image img = headless.render(s, o, &t);
    REQUIRE(img.width == W);
    REQUIRE(img.height == H);
    REQUIRE(img.rgba.size() == std::size_t(W) * H * 4);
    CHECK(t.uploadSeconds >= 0.0);
    CHECK(t.drawSeconds > 0.0);
    CHECK(t.readbackSeconds >= 0.0);
    const glm::vec2 c = rtest::project(Camera(o.camera), {0, 0, 0}, W, H);
    CHECK_FALSE(rtest::matches(pixel(img.rgba, W, int(c.x), int(c.y)), o.background));

    // The legend sits in the top right corner; without it that corner is background.
    auto cornerChanged = [&](const Image& im) {
        int n = 0;
        for (int y = 0; y < H / 2; ++y)
            for (int x = W - 60; x < W; ++x) n += !rtest::matches(pixel(im.rgba, W, x, y), o.background);
        return n;
    };
    CHECK(cornerChanged(img) > 200);
    headless.setLegendVisible(false);
    CHECK(cornerChanged(headless.render(s, o)) == 0);
}
