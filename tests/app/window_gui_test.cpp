// The window as a user meets it, on an X server of its own (Xvfb) so that no other window
// covers it or takes its keys, driven with xdotool for keys and the mouse and ffmpeg's x11grab
// for pictures of the screen: the first view shows the fluid, a slider drag changes exactly
// the parameter under the mouse, typed values arrive, V records a video, and closing prints
// the run's summary. Without Xvfb, xdotool or ffmpeg (.ci/setup installs them) the tests say
// so and pass.
#include <doctest/doctest.h>

#include <stb_image.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <regex>

#include "AppTestUtil.h"
#include "GuiTestUtil.h"

using apptest::TempDir;
using std::chrono::milliseconds;

namespace {

using namespace guitest;

// Fluid pixels of the test scenes, whose speeds stay far below their colour range: the
// colour map's dark purple end, shaded. The panels, the background and the grey obstacles have
// no such colour.
long long fluidPixels(const std::string& png, int* width = nullptr, int* height = nullptr) {
    int w = 0, h = 0, n = 0;
    unsigned char* px = stbi_load(png.c_str(), &w, &h, &n, 4);
    REQUIRE_MESSAGE(px != nullptr, "cannot read " << png);
    long long count = 0;
    for (long long i = 0; i < static_cast<long long>(w) * h; ++i) {
        const int r = px[4 * i], g = px[4 * i + 1], b = px[4 * i + 2];
        count += b > g + 25 && r > g + 15;
    }
    stbi_image_free(px);
    if (width) *width = w;
    if (height) *height = h;
    return count;
}

// The small tank at an image size the screen has room for beside the panels, coloured by a
// speed range it never reaches.
std::string tankScene() {
    std::string s = apptest::readFile(apptest::testScene("small_tank.lua"));
    s = apptest::replaced(s, "width = 320, height = 180", "width = 720, height = 600");
    return apptest::replaced(s, "color_by = \"speed\",", "color_by = \"speed\", color_range = {0, 100},");
}

bool waitForRows(const apptest::fs::path& csv, std::size_t rows, milliseconds timeout) {
    return apptest::waitUntil([&] { return apptest::readCsv(csv).size() >= rows + 1; }, timeout,
                              milliseconds(50));
}

}  // namespace

TEST_CASE("the first view: the whole window shows at least 80 % of the fluid a headless render of that frame shows") {
    if (!haveTools(true)) return;
    PrivateDisplay display;
    TempDir dir("gui-view");
    const auto scene = dir / "tank.lua";
    apptest::writeFile(scene, tankScene());

    // Headless: the scene's own picture of frame 10.
    apptest::Process headless({scene.string(), "--headless", "--frames", "10", "--threads", "1", "--screenshot",
                               (dir / "headless.png").string(), "--no-progress"},
                              dir / "headless.out", dir / "headless.err");
    REQUIRE(headless.wait(milliseconds(60000)) == 0);

    // The window, paused at frame 10 (--frames), then a picture of the whole window.
    apptest::Process run({scene.string(), "--frames", "10", "--threads", "1", "--stats", (dir / "stats.csv").string(),
                          "--ui-map", (dir / "map.txt").string(), "--out", (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    REQUIRE(waitForRows(dir / "stats.csv", 10, milliseconds(60000)));
    // The window sizes itself in its first frames; wait until it has settled.
    XWindow w;
    Rect view;
    apptest::waitUntil([&] {
        w = findWindow("small_tank");
        view = readMap(dir / "map.txt")["view"];
        return w.width > 0 && view.x1 == w.width;
    }, milliseconds(5000), milliseconds(100));
    REQUIRE(w.width > 0);
    std::this_thread::sleep_for(milliseconds(500));  // frame 10 on screen
    const std::string shot = (dir / "window.png").string();
    shell("ffmpeg -loglevel error -y -f x11grab -draw_mouse 0 -video_size " + std::to_string(w.width) + "x" +
          std::to_string(w.height) + " -i \"$DISPLAY+" + std::to_string(w.x) + "," + std::to_string(w.y) +
          "\" -frames:v 1 " + shot);
    shell("xdotool mousemove --window " + w.id + " " + std::to_string(w.width - 100) + " 200 key q");
    const int code = run.wait(milliseconds(30000));
    INFO(apptest::readFile(dir / "run.err"));
    CHECK(code == 0);

    int ww = 0, wh = 0, hw = 0, hh = 0;
    const long long inWindow = fluidPixels(shot, &ww, &wh);
    const long long alone = fluidPixels((dir / "headless.png").string(), &hw, &hh);
    MESSAGE("window " << ww << " x " << wh << ", view " << view.x1 - view.x0 << " x " << view.y1 - view.y0
                      << ": " << inWindow << " fluid pixels; headless " << hw << " x " << hh << ": " << alone);
    CHECK(ww == w.width);
    CHECK(alone > 5000);
    CHECK(inWindow >= 0.8 * alone);
    // The panels sit beside the view, not on it.
    CHECK(view.x0 > 0);
    CHECK(view.x1 == w.width);
}

TEST_CASE("a slider drag changes exactly the parameter under the mouse, a typed value arrives, and closing prints the summary") {
    if (!haveTools(false)) return;
    PrivateDisplay display;
    TempDir dir("gui-drag");
    const auto scene = dir / "tank.lua";
    apptest::writeFile(scene, tankScene());
    apptest::Process run({scene.string(), "--frames", "100000", "--threads", "1", "--ui-map", (dir / "map.txt").string(),
                          "--out", (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    REQUIRE(apptest::waitUntil([&] { return readMap(dir / "map.txt").count("viscosity") > 0; }, milliseconds(60000),
                               milliseconds(50)));
    // The window sizes itself in its first frames; the controls are where they stay once the
    // map's view reaches the window's edge.
    XWindow w;
    std::map<std::string, Rect> map;
    apptest::waitUntil([&] {
        w = findWindow("small_tank");
        map = readMap(dir / "map.txt");
        return w.width > 0 && map["view"].x1 == w.width;
    }, milliseconds(5000), milliseconds(100));
    REQUIRE(!w.id.empty());
    std::this_thread::sleep_for(milliseconds(300));
    map = readMap(dir / "map.txt");
    const std::string win = " --window " + w.id + " ";
    // Ctrl+click on viscosity opens a text field; quick taps type into it and Enter applies.
    const Rect v = map["viscosity"];
    REQUIRE(v.x1 > v.x0);
    shell("xdotool mousemove" + win + std::to_string(v.cx()) + " " + std::to_string(v.cy()) +
          " sleep 0.2 keydown ctrl click 1 keyup ctrl sleep 0.3 key --delay 1 ctrl+a BackSpace 0 period 0 7 Return sleep 0.5");
    // Scroll the sidebar with the wheel until the gravity sliders are in sight.
    // One notch at a time, each taking effect (the map changes) before the next.
    for (int k = 0; k < 30 && !(map.count("gravity_x") && map.count("gravity_y") && map.count("gravity_z")); ++k) {
        const std::string before = apptest::readFile(dir / "map.txt");
        shell("xdotool mousemove" + win + std::to_string(v.cx()) + " " + std::to_string(v.cy()) + " click 5");
        apptest::waitUntil([&] { return apptest::readFile(dir / "map.txt") != before; }, milliseconds(5000),
                           milliseconds(20));
        map = readMap(dir / "map.txt");
    }
    const Rect g = map["gravity_y"];
    REQUIRE(g.x1 > g.x0);
    // The other gravity components sit right above and below: a drag that slipped would hit them.
    REQUIRE(map["gravity_x"].y1 <= g.y0 + 1);
    REQUIRE(map["gravity_z"].y0 >= g.y1 - 1);
    // Drag gravity_y 60 pixels to the right, in small steps as a hand would.
    std::string drag = "xdotool mousemove" + win + std::to_string(g.cx()) + " " + std::to_string(g.cy()) +
                       " sleep 0.2 mousedown 1 sleep 0.2";
    for (int k = 1; k <= 6; ++k)
        drag += " mousemove" + win + std::to_string(g.cx() + 10 * k) + " " + std::to_string(g.cy()) + " sleep 0.1";
    drag += " mouseup 1 sleep 0.3";
    shell(drag);
    // q over the view quits. Events are handed on one change per key a frame, so at a slow
    // frame rate (software GL on a busy machine) the queue takes a while to drain; q waits
    // its turn behind them.
    shell("xdotool mousemove" + win + std::to_string(w.width - 100) + " 200 sleep 0.2 key q");
    const int code = run.wait(milliseconds(30000));
    const std::string out = apptest::readFile(dir / "run.out");
    INFO(out);
    INFO(apptest::readFile(dir / "run.err"));
    REQUIRE(code == 0);

    // The summary: the paper's tables, then the parameters that differ from the script.
    CHECK(out.find("sphsim: closed small_tank after") != std::string::npos);
    CHECK(out.find("Table 1.") != std::string::npos);
    CHECK(out.find("Table 2.") != std::string::npos);
    const auto changedAt = out.find("parameters changed from the script:\n");
    REQUIRE(changedAt != std::string::npos);
    std::istringstream lines(out.substr(changedAt));
    std::string line;
    std::getline(lines, line);
    std::map<std::string, double> changed;
    while (std::getline(lines, line)) {
        std::smatch m;
        if (std::regex_search(line, m, std::regex("^  (\\w+) = (\\S+)"))) changed[m[1]] = std::stod(m[2]);
    }
    CHECK(changed.size() == 2);
    REQUIRE(changed.count("gravity_y") == 1);
    CHECK(changed["gravity_y"] > -9.8);  // dragged right: less downward
    CHECK(changed["gravity_y"] < -5.0);  // 60 pixels at 0.5 % of the value per pixel
    REQUIRE(changed.count("viscosity") == 1);
    CHECK(changed["viscosity"] == doctest::Approx(0.07));
}

TEST_CASE("V records a video of the view whose frame count and size ffprobe confirms") {
    if (!haveTools(true)) return;
    PrivateDisplay display;
    TempDir dir("gui-video");
    const auto scene = dir / "tank.lua";
    apptest::writeFile(scene, tankScene());
    apptest::Process run({scene.string(), "--frames", "100000", "--threads", "1", "--stats", (dir / "stats.csv").string(),
                          "--ui-map", (dir / "map.txt").string(), "--out", (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    REQUIRE(waitForRows(dir / "stats.csv", 2, milliseconds(60000)));
    const XWindow w = findWindow("small_tank");
    REQUIRE(!w.id.empty());
    const std::string win = " --window " + w.id + " ";
    shell("xdotool mousemove" + win + std::to_string(w.width - 100) + " 200 sleep 0.2 key v");
    const std::size_t start = apptest::readCsv(dir / "stats.csv").size();
    REQUIRE(waitForRows(dir / "stats.csv", start + 30, milliseconds(60000)));
    shell("xdotool key v sleep 0.3 key q");
    REQUIRE(run.wait(milliseconds(30000)) == 0);
    const std::string err = apptest::readFile(dir / "run.err");
    INFO(err);
    std::smatch m;
    REQUIRE(std::regex_search(err, m, std::regex("recorded (\\d+) frames to (\\S+\\.mp4)")));
    const int frames = std::stoi(m[1]);
    const std::string file = m[2];
    CHECK(frames >= 30);
    const std::string probe = shell("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                    "stream=nb_read_frames,width,height -of csv=p=0 '" + file + "'");
    MESSAGE("ffprobe: " << probe);
    int pw = 0, ph = 0, pn = 0;
    REQUIRE(std::sscanf(probe.c_str(), "%d,%d,%d", &pw, &ph, &pn) == 3);
    const Rect view = readMap(dir / "map.txt")["view"];
    CHECK(pw == ((view.x1 - view.x0) & ~1));
    CHECK(ph == ((view.y1 - view.y0) & ~1));
    CHECK(pn == frames);
}

TEST_CASE("headless --video writes every frame, as ffprobe counts them") {
    if (std::system("command -v ffprobe > /dev/null 2>&1") != 0) {
        MESSAGE("skipped: ffmpeg is not installed (.ci/setup installs it)");
        return;
    }
    TempDir dir("video");
    const auto file = dir / "run.mp4";
    apptest::Process run({apptest::testScene("small_tank.lua").string(), "--headless", "--frames", "12", "--threads", "1",
                          "--video", file.string(), "--no-progress"},
                         dir / "run.out", dir / "run.err");
    const int code = run.wait(milliseconds(60000));
    INFO(apptest::readFile(dir / "run.err"));
    REQUIRE(code == 0);
    const std::string probe = shell("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                    "stream=nb_read_frames,width,height -of csv=p=0 '" + file.string() + "'");
    CHECK(probe == "320,180,12\n");
}
