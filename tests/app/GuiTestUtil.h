// Shared code of the window tests that drive the GUI: a private X server (Xvfb), xdotool, the
// --ui-map file, and pictures of the screen (ffmpeg's x11grab).
#pragma once

#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "AppTestUtil.h"

namespace guitest {

inline bool haveTools(bool needFfmpeg) {
    if (std::system("command -v Xvfb > /dev/null 2>&1") != 0 || std::system("command -v xdotool > /dev/null 2>&1") != 0 ||
        (needFfmpeg && std::system("command -v ffmpeg > /dev/null 2>&1") != 0)) {
        MESSAGE("skipped: Xvfb, xdotool or ffmpeg is not installed (.ci/setup installs them)");
        return false;
    }
    return true;
}

// An Xvfb server for one test, 1280 x 800; DISPLAY points at it while it lives.
class PrivateDisplay {
public:
    PrivateDisplay() {
        int fds[2];
        REQUIRE(::pipe(fds) == 0);
        const std::string fd = std::to_string(fds[1]);
        std::vector<std::string> args{"Xvfb", "-displayfd", fd, "-screen", "0", "1280x800x24", "-nolisten", "tcp"};
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addclose(&actions, fds[0]);
        posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
        const int rc = posix_spawnp(&pid_, "Xvfb", &actions, nullptr, argv.data(), environ);
        posix_spawn_file_actions_destroy(&actions);
        ::close(fds[1]);
        REQUIRE_MESSAGE(rc == 0, "cannot start Xvfb");
        // Xvfb writes its display number when it is ready for clients.
        std::string number;
        char c;
        while (::read(fds[0], &c, 1) == 1 && c != '\n') number += c;
        ::close(fds[0]);
        REQUIRE_MESSAGE(!number.empty(), "Xvfb did not start");
        if (const char* old = std::getenv("DISPLAY")) previous_ = old;
        ::setenv("DISPLAY", (":" + number).c_str(), 1);
    }
    ~PrivateDisplay() {
        if (previous_.empty()) ::unsetenv("DISPLAY");
        else ::setenv("DISPLAY", previous_.c_str(), 1);
        ::kill(pid_, SIGTERM);
        int status = 0;
        ::waitpid(pid_, &status, 0);
    }

private:
    pid_t pid_ = -1;
    std::string previous_;
};

// Runs a shell command and returns its standard output.
inline std::string shell(const std::string& command) {
    std::string out;
    if (FILE* p = ::popen(command.c_str(), "r")) {
        char buf[4096];
        while (const std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
        ::pclose(p);
    }
    return out;
}

struct Rect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int cx() const { return (x0 + x1) / 2; }
    int cy() const { return (y0 + y1) / 2; }
};

// The --ui-map file: "name x0 y0 x1 y1" per line.
inline std::map<std::string, Rect> readMap(const apptest::fs::path& p) {
    std::map<std::string, Rect> m;
    std::istringstream in(apptest::readFile(p));
    std::string name;
    Rect r;
    while (in >> name >> r.x0 >> r.y0 >> r.x1 >> r.y1) m[name] = r;
    return m;
}

// The window of the scene, once it is mapped: its X id and geometry.
struct XWindow {
    std::string id;
    int x = 0, y = 0, width = 0, height = 0;
};

inline XWindow findWindow(const std::string& sceneName) {
    XWindow w;
    w.id = shell("xdotool search --sync --name 'sphsim - " + sceneName + "' | head -n 1");
    while (!w.id.empty() && (w.id.back() == '\n' || w.id.back() == ' ')) w.id.pop_back();
    const std::string geometry = shell("xdotool getwindowgeometry --shell " + w.id);
    std::smatch m;
    if (std::regex_search(geometry, m, std::regex("X=(-?\\d+)\\s+Y=(-?\\d+)\\s+WIDTH=(\\d+)\\s+HEIGHT=(\\d+)"))) {
        w.x = std::stoi(m[1]);
        w.y = std::stoi(m[2]);
        w.width = std::stoi(m[3]);
        w.height = std::stoi(m[4]);
    }
    return w;
}

// A picture of the whole window (x11grab of its screen area) into png.
inline void captureWindow(const XWindow& w, const std::string& png) {
    shell("ffmpeg -loglevel error -y -f x11grab -draw_mouse 0 -video_size " + std::to_string(w.width) + "x" +
          std::to_string(w.height) + " -i \"$DISPLAY+" + std::to_string(w.x) + "," + std::to_string(w.y) +
          "\" -frames:v 1 " + png);
}

// The status line's text as the --ui-map file last gave it ("" if none).
inline std::string statusText(const apptest::fs::path& map) {
    std::istringstream in(apptest::readFile(map));
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("#status ", 0) == 0) return line.substr(8);
    return {};
}

}  // namespace guitest
