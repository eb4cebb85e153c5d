// The window run in surface mode: the scene's render.mode = "surface" reaches the window's
// renderer, and its screenshot shows water where the points-mode screenshot shows coloured
// spheres. Without DISPLAY the test says so and passes.
#include <doctest/doctest.h>

#include <stb_image.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "AppTestUtil.h"

using apptest::TempDir;
using std::chrono::milliseconds;

namespace {

// A screenshot of the small tank after 4 frames in a window, with the given render table keys.
std::vector<unsigned char> screenshot(const TempDir& dir, const std::string& name, const std::string& keys, int& w,
                                      int& h) {
    std::string scene = apptest::readFile(apptest::testScene("small_tank.lua"));
    const std::string key = "color_by = \"speed\"";
    REQUIRE(scene.find(key) != std::string::npos);
    scene.replace(scene.find(key), key.size(), keys + key);
    const auto file = dir / (name + ".lua");
    apptest::writeFile(file, scene);
    const auto shot = dir / (name + ".png");
    apptest::Process run({file.string(), "--quit-after-frames", "4", "--screenshot", shot.string(), "--threads", "1",
                          "--out", (dir / "out").string()},
                         dir / (name + ".out"), dir / (name + ".err"));
    const int code = run.wait(milliseconds(60000));
    const std::string err = apptest::readFile(dir / (name + ".err"));
    INFO(err);
    REQUIRE(code == 0);
    CHECK(err.find("running headless") == std::string::npos);
    int channels = 0;
    unsigned char* pixels = stbi_load(shot.c_str(), &w, &h, &channels, 4);
    REQUIRE(pixels != nullptr);
    std::vector<unsigned char> rgba(pixels, pixels + 4 * w * h);
    stbi_image_free(pixels);
    return rgba;
}

}  // namespace

TEST_CASE("the window draws a scene in surface mode as water") {
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display) {
        MESSAGE("skipped: no DISPLAY (run under xvfb-run -a to test the window)");
        return;
    }
    TempDir dir("surface-window");
    int w = 0, h = 0, w0 = 0, h0 = 0;
    const auto surface = screenshot(dir, "surface", "mode = \"surface\", ", w, h);
    const auto points = screenshot(dir, "points", "", w0, h0);
    REQUIRE(w == w0);
    REQUIRE(h == h0);
    long long blue = 0, differ = 0;
    for (int i = 0; i < w * h; ++i) {
        const unsigned char* p = &surface[4 * i];
        const unsigned char* q = &points[4 * i];
        blue += p[2] > 90 && p[2] > p[0] + 40;  // water
        differ += std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > 40;
    }
    MESSAGE(w << " x " << h << ", " << blue << " blue pixels, " << differ << " differ from points mode");
    CHECK(blue > w * h / 100);
    CHECK(differ > w * h / 100);
}

namespace {

// Pixels of the fluid (bluish, unlike the grey background, obstacles and lines) that stand out
// from their neighbours on both sides, across or along: speckles. A smooth surface, however
// shaded, changes gradually from pixel to pixel.
double speckleShare(const std::vector<unsigned char>& rgba, int w, int h, long long* fluid = nullptr) {
    auto at = [&](int x, int y) { return &rgba[4 * (static_cast<std::size_t>(y) * w + x)]; };
    auto isFluid = [&](int x, int y) {
        const unsigned char* p = at(x, y);
        return p[2] > p[0] + 30 && p[2] > 50;
    };
    auto luma = [&](int x, int y) {
        const unsigned char* p = at(x, y);
        return 0.3 * p[0] + 0.59 * p[1] + 0.11 * p[2];
    };
    long long n = 0, speckles = 0;
    for (int y = 1; y + 1 < h; ++y)
        for (int x = 1; x + 1 < w; ++x) {
            if (!isFluid(x, y) || !isFluid(x - 1, y) || !isFluid(x + 1, y) || !isFluid(x, y - 1) || !isFluid(x, y + 1))
                continue;
            ++n;
            const double l = luma(x, y);
            const double dx = l - 0.5 * (luma(x - 1, y) + luma(x + 1, y));
            const double dy = l - 0.5 * (luma(x, y - 1) + luma(x, y + 1));
            speckles += std::abs(dx) > 10.0 || std::abs(dy) > 10.0;
        }
    if (fluid) *fluid = n;
    return n > 0 ? static_cast<double>(speckles) / n : 0.0;
}

}  // namespace

TEST_CASE("surface mode, early in the dam break: the column's faces are smooth, without speckles") {
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display) {
        MESSAGE("skipped: no DISPLAY (run under xvfb-run -a to test the window)");
        return;
    }
    TempDir dir("surface-speckles");
    const auto shot = dir / "dam.png";
    // Frame 6: the gate has not moved yet, the column stands as it was built.
    apptest::Process run({(apptest::sourceDir() / "scripts/dam_break.lua").string(), "--set", "surface=1", "--set",
                          "particles=3000", "--quit-after-frames", "6", "--screenshot", shot.string(), "--threads", "1",
                          "--out", (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    const int code = run.wait(milliseconds(120000));
    INFO(apptest::readFile(dir / "run.err"));
    REQUIRE(code == 0);
    int w = 0, h = 0, channels = 0;
    unsigned char* pixels = stbi_load(shot.c_str(), &w, &h, &channels, 4);
    REQUIRE(pixels != nullptr);
    const std::vector<unsigned char> rgba(pixels, pixels + 4 * w * h);
    stbi_image_free(pixels);
    long long fluid = 0;
    const double share = speckleShare(rgba, w, h, &fluid);
    MESSAGE(w << " x " << h << ": " << fluid << " fluid pixels inside the surface, " << 100.0 * share << " % speckles");
    CHECK(fluid > w * h / 20);
    // Sampling every second or third texel in the depth filter left 9 % here; what remains is
    // the highlight along the column's top edge and a few pixels at the silhouette.
    CHECK(share < 0.06);
}
