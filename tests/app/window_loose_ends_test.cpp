// The window as a user meets it, on a private X server (Xvfb) driven with xdotool, read back
// through the --ui-map file and pictures of the screen: the Probes tab plots, the tables on
// close add up, a density edit of a shipped scene gets a density range, a save keeps a slider
// edit, the status line follows the newest event, the sidebar's labels fit, a recording has
// the scene's clock, and the run pauses at the scene's end. Without Xvfb, xdotool or ffmpeg
// (.ci/setup installs them) the tests say so and pass.
#include <doctest/doctest.h>

#include <stb_image.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <regex>

#include "AppTestUtil.h"
#include "GuiTestUtil.h"

using apptest::TempDir;
using namespace guitest;
using std::chrono::milliseconds;

namespace {

bool waitForRows(const apptest::fs::path& csv, std::size_t rows, milliseconds timeout) {
    return apptest::waitUntil([&] { return apptest::readCsv(csv).size() >= rows + 1; }, timeout, milliseconds(50));
}

// The window of the scene once its size has settled (the map's view reaches its right edge).
XWindow settledWindow(const std::string& sceneName, const apptest::fs::path& map) {
    XWindow w;
    apptest::waitUntil([&] {
        w = findWindow(sceneName);
        return w.width > 0 && readMap(map)["view"].x1 == w.width;
    }, milliseconds(10000), milliseconds(100));
    std::this_thread::sleep_for(milliseconds(300));
    return w;
}

bool waitForStatus(const apptest::fs::path& map, const std::string& part, milliseconds timeout) {
    return apptest::waitUntil([&] { return statusText(map).find(part) != std::string::npos; }, timeout, milliseconds(50));
}

std::string win(const XWindow& w) { return " --window " + w.id + " "; }

// q over the view closes the window.
void quit(const XWindow& w) { shell("xdotool mousemove" + win(w) + std::to_string(w.width - 60) + " 100 sleep 0.2 key q"); }

}  // namespace

TEST_CASE("the Probes tab plots the MARIN probes' samples") {
    if (!haveTools(true)) return;
    PrivateDisplay display;
    TempDir dir("gui-probes");
    const auto map = dir / "map.txt";
    apptest::Process run({(apptest::sourceDir() / "scripts/validation/marin_dam_break.lua").string(), "--set",
                          "particle_spacing=0.08", "--frames", "100000", "--threads", "1", "--stats",
                          (dir / "stats.csv").string(), "--ui-map", map.string(), "--out", (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    REQUIRE(apptest::waitUntil([&] { return readMap(map).count("tab:Probes") > 0; }, milliseconds(60000), milliseconds(50)));
    const XWindow w = settledWindow("marin_dam_break", map);
    REQUIRE(!w.id.empty());
    REQUIRE(waitForRows(dir / "stats.csv", 5, milliseconds(60000)));
    // Click the tab until its plots are in the map (a click in the window's first busy frames
    // can go astray).
    INFO(apptest::readFile(map));
    Rect plot;
    auto plotShown = [&] {
        for (const auto& [name, r] : readMap(map))
            if (name.rfind("probe:", 0) == 0) {
                plot = r;
                return true;
            }
        return false;
    };
    for (int k = 0; k < 5 && !plotShown(); ++k) {
        const Rect tab = readMap(map)["tab:Probes"];
        shell("xdotool mousemove" + win(w) + std::to_string(tab.cx()) + " " + std::to_string(tab.cy()) + " sleep 0.2 click 1");
        apptest::waitUntil(plotShown, milliseconds(3000), milliseconds(50));
    }
    REQUIRE(plotShown());
    std::this_thread::sleep_for(milliseconds(500));
    const std::string shot = (dir / "window.png").string();
    captureWindow(w, shot);
    quit(w);
    CHECK(run.wait(milliseconds(30000)) == 0);

    // The plot's frame holds a line: pixels of ImGui's plot-line grey (156, 156, 156).
    int iw = 0, ih = 0, n = 0;
    unsigned char* px = stbi_load(shot.c_str(), &iw, &ih, &n, 4);
    REQUIRE(px != nullptr);
    long long line = 0;
    for (int y = std::max(plot.y0, 0); y < std::min(plot.y1, ih); ++y)
        for (int x = std::max(plot.x0, 0); x < std::min(plot.x1, iw); ++x) {
            const unsigned char* p = px + 4 * (static_cast<long long>(y) * iw + x);
            line += std::abs(p[0] - 156) < 20 && std::abs(p[1] - 156) < 20 && std::abs(p[2] - 156) < 20;
        }
    stbi_image_free(px);
    MESSAGE("plot " << plot.x1 - plot.x0 << " x " << plot.y1 - plot.y0 << ": " << line << " line pixels");
    CHECK(plot.x1 - plot.x0 > 100);
    CHECK(line > (plot.x1 - plot.x0) / 2);
}

TEST_CASE("the tables printed on close add up to no more than the run's wall time") {
    if (!haveTools(false)) return;
    PrivateDisplay display;
    TempDir dir("gui-tables");
    const auto start = apptest::Clock::now();
    apptest::Process run({apptest::testScene("small_tank.lua").string(), "--quit-after-frames", "60", "--threads", "1",
                          "--out", (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    REQUIRE(run.wait(milliseconds(120000)) == 0);
    const double wallMs = 1000.0 * std::chrono::duration<double>(apptest::Clock::now() - start).count();
    const std::string out = apptest::readFile(dir / "run.out");
    INFO(out);
    std::smatch m;
    REQUIRE(std::regex_search(out, m, std::regex("the four parts cover ([0-9.]+) of ([0-9.]+) ms")));
    const double parts = std::stod(m[1]), total = std::stod(m[2]);
    REQUIRE(std::regex_search(out, m, std::regex("the run took ([0-9.]+) ms of wall time")));
    const double ranMs = std::stod(m[1]);
    REQUIRE(std::regex_search(out, m, std::regex("draw per drawn frame: ([0-9.]+) ms")));
    const double drawPerFrame = std::stod(m[1]);
    int drawn = 60;
    if (std::regex_search(out, m, std::regex("those of the (\\d+) of (\\d+) frames drawn"))) drawn = std::stoi(m[1]);
    MESSAGE("parts " << parts << " ms, total " << total << " ms, run " << ranMs << " ms (outside: " << wallMs << " ms), "
                     << drawn << " frames drawn at " << drawPerFrame << " ms");
    CHECK(ranMs <= wallMs);
    CHECK(parts <= ranMs);
    CHECK(total <= ranMs);
    CHECK(drawn * drawPerFrame <= ranMs);
    CHECK(out.find("a run without a window") == std::string::npos);
}

TEST_CASE("a density edit of the shipped dam break colours density on an automatic range") {
    if (!haveTools(false)) return;
    PrivateDisplay display;
    TempDir dir("gui-density");
    const auto scene = dir / "dam_break.lua";
    const std::string text = apptest::readFile(apptest::sourceDir() / "scripts/dam_break.lua");
    apptest::writeFile(scene, text);
    const auto map = dir / "map.txt";
    apptest::Process run({scene.string(), "--set", "particles=1000", "--set", "image_width=640", "--frames", "100000",
                          "--threads", "1", "--ui-map", map.string(), "--out", (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    REQUIRE(apptest::waitUntil([&] { return apptest::readFile(map).find("#range speed fixed") != std::string::npos; },
                               milliseconds(60000), milliseconds(50)));
    apptest::renameSave(scene, apptest::replaced(text, "color_by = \"speed\"", "color_by = \"density\""));
    // The reload shows in the status line; the range in use is density's own.
    REQUIRE(waitForStatus(map, "reloaded", milliseconds(20000)));
    std::string range;
    REQUIRE(apptest::waitUntil([&] {
        const std::string m = apptest::readFile(map);
        const auto at = m.find("#range ");
        range = at == std::string::npos ? "" : m.substr(at, m.find('\n', at) - at);
        return range.find("density") != std::string::npos;
    }, milliseconds(10000), milliseconds(50)));
    MESSAGE(range);
    double lo = 0, hi = 0;
    char mode[32] = {}, kind[32] = {};
    REQUIRE(std::sscanf(range.c_str(), "#range %31s %31s %lf %lf", mode, kind, &lo, &hi) == 4);
    CHECK(std::string(kind) == "automatic");
    CHECK(lo > 6.86);  // densities (the paper's units), not the speed range 0 .. 6.86
    CHECK(hi > lo);
    quit(findWindow("dam_break"));
    CHECK(run.wait(milliseconds(30000)) == 0);
}

TEST_CASE("a save after a slider edit keeps the edit, and the status line shows reloaded after a fix") {
    if (!haveTools(false)) return;
    PrivateDisplay display;
    TempDir dir("gui-keep");
    const auto scene = dir / "tank.lua";
    const std::string text = apptest::replaced(apptest::readFile(apptest::testScene("small_tank.lua")),
                                               "width = 320, height = 180", "width = 720, height = 600");
    apptest::writeFile(scene, text);
    const auto map = dir / "map.txt";
    apptest::Process run({scene.string(), "--frames", "100000", "--threads", "1", "--ui-map", map.string(), "--out",
                          (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    REQUIRE(apptest::waitUntil([&] { return readMap(map).count("viscosity") > 0; }, milliseconds(60000), milliseconds(50)));
    const XWindow w = settledWindow("small_tank", map);
    REQUIRE(!w.id.empty());
    // Type 0.07 into viscosity (Ctrl+click opens a text field).
    const Rect v = readMap(map)["viscosity"];
    REQUIRE(v.x1 > v.x0);
    shell("xdotool mousemove" + win(w) + std::to_string(v.cx()) + " " + std::to_string(v.cy()) +
          " sleep 0.2 keydown ctrl click 1 keyup ctrl sleep 0.3 key --delay 1 ctrl+a BackSpace 0 period 0 7 Return sleep 0.5");
    // P: a screenshot, the newest event.
    shell("xdotool mousemove" + win(w) + std::to_string(w.width - 60) + " 100 sleep 0.2 key p");
    REQUIRE(waitForStatus(map, "screenshot", milliseconds(10000)));
    // A broken save, then its fix, which also changes the gravity but not the viscosity.
    apptest::renameSave(scene, apptest::replaced(text, "preset = \"paper\",", "preset = \"paper\",,"));
    REQUIRE(waitForStatus(map, "rejected", milliseconds(20000)));
    apptest::renameSave(scene, apptest::replaced(text, "params = { viscosity = 0.05 }",
                                                 "params = { viscosity = 0.05, gravity_y = -9.0 }"));
    REQUIRE(waitForStatus(map, "reloaded", milliseconds(20000)));
    const std::string status = statusText(map);
    MESSAGE("status: " << status);
    CHECK(status.find("kept your edit of viscosity = 0.07") != std::string::npos);
    CHECK((status.find("(just now)") != std::string::npos || status.find(" s ago)") != std::string::npos));
    quit(w);
    const int code = run.wait(milliseconds(30000));
    const std::string out = apptest::readFile(dir / "run.out");
    INFO(out);
    INFO(apptest::readFile(dir / "run.err"));
    REQUIRE(code == 0);
    CHECK(out.find("  viscosity = 0.07 (the script says 0.05)") != std::string::npos);
    CHECK(out.find("gravity_y") == std::string::npos);  // the save's value is the script's
}

TEST_CASE("the sidebar fits its labels, lists the running solver's groups first, and can be dragged wider") {
    if (!haveTools(false)) return;
    PrivateDisplay display;
    TempDir dir("gui-sidebar");
    const auto map = dir / "map.txt";
    // DFSPH: its group, with the longest names, is open; WCSPH's is last and closed.
    apptest::Process run({apptest::testScene("small_tank.lua").string(), "--set", "solver=dfsph", "--frames", "100000",
                          "--threads", "1", "--ui-map", map.string(), "--out", (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    REQUIRE(apptest::waitUntil([&] { return readMap(map).count("dfsph_divergence_tolerance") > 0; }, milliseconds(60000),
                               milliseconds(50)));
    const XWindow w = settledWindow("small_tank", map);
    REQUIRE(!w.id.empty());
    std::map<std::string, Rect> m = readMap(map);
    const Rect side = m["sidebar"];
    REQUIRE(side.x1 > side.x0);
    int controls = 0;
    for (const auto& [name, r] : m) {
        if (name == "view" || name == "sidebar" || name.find(':') != std::string::npos) continue;
        ++controls;
        CAPTURE(name);
        CHECK(r.x1 <= side.x1);  // the label, at the control's right, is not cut
    }
    CHECK(controls > 10);
    CHECK(m.count("stiffness") == 1);
    CHECK(m.count("artificial_viscosity") == 0);  // WCSPH's group is closed
    CHECK(m["group:dfsph"].y0 < m["group:forces"].y0);
    CHECK(m["group:forces"].y0 < m["group:wcsph"].y0);  // the unused group comes last

    // Drag the sidebar's right edge 80 pixels to the right: the view gives way.
    const int edge = m["view"].x0 - 2, y = (side.y0 + side.y1) / 2;
    std::string drag = "xdotool mousemove" + win(w) + std::to_string(edge) + " " + std::to_string(y) +
                       " sleep 0.3 mousedown 1 sleep 0.2";
    for (int k = 1; k <= 8; ++k) drag += " mousemove" + win(w) + std::to_string(edge + 10 * k) + " " + std::to_string(y) + " sleep 0.1";
    drag += " mouseup 1 sleep 0.5";
    shell(drag);
    int viewX0 = 0;
    apptest::waitUntil([&] {
        viewX0 = readMap(map)["view"].x0;
        return viewX0 >= m["view"].x0 + 60;
    }, milliseconds(5000), milliseconds(50));
    MESSAGE("view from x = " << m["view"].x0 << " to " << viewX0 << " after the drag");
    CHECK(viewX0 >= m["view"].x0 + 60);
    CHECK(viewX0 <= m["view"].x0 + 100);
    quit(w);
    CHECK(run.wait(milliseconds(30000)) == 0);
}

TEST_CASE("a recording has one video frame per output frame at the scene's output fps, as its status line says") {
    if (!haveTools(true)) return;
    PrivateDisplay display;
    TempDir dir("gui-clock");
    const auto map = dir / "map.txt";
    apptest::Process run({apptest::testScene("small_tank.lua").string(), "--frames", "100000", "--threads", "1", "--stats",
                          (dir / "stats.csv").string(), "--ui-map", map.string(), "--out", (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    REQUIRE(waitForRows(dir / "stats.csv", 2, milliseconds(60000)));
    const XWindow w = settledWindow("small_tank", map);
    REQUIRE(!w.id.empty());
    shell("xdotool mousemove" + win(w) + std::to_string(w.width - 60) + " 100 sleep 0.2 key v");
    REQUIRE(waitForStatus(map, "recording to", milliseconds(10000)));
    std::this_thread::sleep_for(milliseconds(2000));
    shell("xdotool key v");
    REQUIRE(waitForStatus(map, "recorded", milliseconds(10000)));
    const std::string status = statusText(map);
    MESSAGE("status: " << status);
    std::smatch m;
    REQUIRE(std::regex_search(status, m, std::regex("recorded (\\d+) frames to (\\S+\\.mp4): ([0-9.]+) s of video at 120 fps, "
                                                    "one frame per output frame \\(simulated t = ([0-9.]+) \\.\\. ([0-9.]+) s\\)")));
    const int frames = std::stoi(m[1]);
    const std::string file = m[2];
    const double seconds = std::stod(m[3]), t0 = std::stod(m[4]), t1 = std::stod(m[5]);
    quit(w);
    REQUIRE(run.wait(milliseconds(30000)) == 0);
    CHECK(frames >= 10);
    CHECK(std::abs(seconds - frames / 120.0) <= 0.006);  // stated to the hundredth
    // Every output frame from the first to the last recorded is in the video, once.
    CHECK(frames == static_cast<int>(std::lround((t1 - t0) * 120.0)) + 1);
    const std::string probe = shell("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                    "stream=nb_read_frames,r_frame_rate -of csv=p=0 '" + file + "'");
    MESSAGE("ffprobe: " << probe);
    CHECK(probe == "120/1," + std::to_string(frames) + "\n");
}

TEST_CASE("the window pauses at the scene's last output frame, says so, and Space runs on") {
    if (!haveTools(false)) return;
    PrivateDisplay display;
    TempDir dir("gui-end");
    const auto map = dir / "map.txt";
    const auto stats = dir / "stats.csv";
    // The test tank ends at frame 12.
    apptest::Process run({apptest::testScene("small_tank.lua").string(), "--threads", "1", "--stats", stats.string(),
                          "--ui-map", map.string(), "--out", (dir / "out").string()},
                         dir / "run.out", dir / "run.err");
    REQUIRE(waitForStatus(map, "end of the scene", milliseconds(60000)));
    const std::string status = statusText(map);
    MESSAGE("status: " << status);
    CHECK(status.find("frame 12") != std::string::npos);
    CHECK(status.find("Space") != std::string::npos);
    std::this_thread::sleep_for(milliseconds(500));
    CHECK(apptest::readCsv(stats).size() == 13);  // header and frames 1 .. 12, no more
    const XWindow w = findWindow("small_tank");
    shell("xdotool mousemove" + win(w) + std::to_string(w.width - 60) + " 100 sleep 0.2 key space");
    CHECK(waitForRows(stats, 20, milliseconds(30000)));
    quit(w);
    CHECK(run.wait(milliseconds(30000)) == 0);
}
