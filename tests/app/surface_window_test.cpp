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
