// The window run under an X server (Xvfb in CI): it opens, renders the scene, and the
// --screenshot PNG shows the particles. Without DISPLAY the test says so and passes.
#include <doctest/doctest.h>

#include <stb_image.h>

#include <cstdlib>
#include <set>

#include "AppTestUtil.h"

using apptest::TempDir;
using std::chrono::milliseconds;

TEST_CASE("the window opens, runs the scene and its screenshot shows particles") {
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display) {
        MESSAGE("skipped: no DISPLAY (run under xvfb-run -a to test the window)");
        return;
    }
    TempDir dir("window");
    const auto shot = dir / "shot.png";
    apptest::Process run({apptest::testScene("small_tank.lua").string(), "--quit-after-frames", "10", "--screenshot",
                          shot.string(), "--threads", "1", "--out", (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    const int code = run.wait(milliseconds(60000));
    const std::string err = apptest::readFile(dir / "run.err");
    INFO(err);
    REQUIRE(code == 0);
    CHECK(err.find("running headless") == std::string::npos);  // it really was a window
    CHECK(err.find("(frame 10)") != std::string::npos);

    int w = 0, h = 0, channels = 0;
    unsigned char* pixels = stbi_load(shot.c_str(), &w, &h, &channels, 4);
    REQUIRE(pixels != nullptr);
    CHECK(w >= 320);
    CHECK(h >= 180);
    // The background is one colour; particles, boxes and the legend bring many more.
    const unsigned char* bg = pixels + ((h - 1) * w) * 4;  // bottom-left corner: background
    std::set<unsigned> colours;
    long long notBackground = 0, greenish = 0;
    for (int i = 0; i < w * h; ++i) {
        const unsigned char* p = pixels + 4 * i;
        colours.insert(p[0] << 16 | p[1] << 8 | p[2]);
        notBackground += std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) > 30;
        greenish += p[1] > 100 && p[1] > p[2] && p[0] < 200;  // viridis' middle and top: the fluid
    }
    stbi_image_free(pixels);
    MESSAGE(w << " x " << h << ", " << colours.size() << " colours, " << notBackground << " non-background pixels");
    CHECK(colours.size() > 200);
    CHECK(notBackground > w * h / 50);
    CHECK(greenish > 500);
}
