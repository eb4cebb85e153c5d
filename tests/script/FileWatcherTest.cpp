// FileWatcher: saves are noticed quickly, in place or by rename, and nothing else is reported.
#include <doctest/doctest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "FileWatcher.h"
#include "TestUtil.h"

using namespace sph::script;
using sph::script::test::TempDir;
using Clock = std::chrono::steady_clock;

namespace {

// Waits up to limit for a change; returns how long it took, or nothing.
std::optional<Clock::duration> waitForChange(FileWatcher& w, Clock::duration limit) {
    const auto start = Clock::now();
    while (Clock::now() - start < limit) {
        if (w.takeChange()) return Clock::now() - start;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return std::nullopt;
}

const auto kLimit = std::chrono::milliseconds(500);

}  // namespace

TEST_CASE("a plain write is noticed within 0.5 s, once") {
    TempDir dir;
    const std::string path = dir.write("scene.lua", "scene {}\n");
    FileWatcher w;
    w.start({path});
    CHECK(w.running());
    dir.write("scene.lua", "scene { name = 'changed' }\n");
    CHECK(waitForChange(w, kLimit).has_value());
    CHECK_FALSE(w.takeChange());
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    CHECK_FALSE(w.takeChange());  // reported once
    w.stop();
    CHECK_FALSE(w.running());
}

TEST_CASE("a save by writing a new file and renaming it over the old one is noticed") {
    TempDir dir;
    const std::string path = dir.write("scene.lua", "scene {}\n");
    FileWatcher w;
    w.start({path});
    const std::string tmp = dir.write(".scene.lua.swp", "scene {}\n");  // same size and content
    std::filesystem::rename(tmp, path);
    CHECK(waitForChange(w, kLimit).has_value());
}

TEST_CASE("nothing changed: nothing reported") {
    TempDir dir;
    const std::string a = dir.write("a.lua", "x");
    FileWatcher w;
    w.start({a, dir.file("missing.lua")});
    std::this_thread::sleep_for(std::chrono::milliseconds(350));
    CHECK_FALSE(w.takeChange());
}

TEST_CASE("includes: a change in any watched file counts and setFiles keeps the old baseline") {
    TempDir dir;
    const std::string a = dir.write("a.lua", "a");
    const std::string b = dir.write("b.lua", "b");
    FileWatcher w;
    w.start({a});
    w.setFiles({a, b});
    CHECK(w.files().size() == 2);
    dir.write("b.lua", "bb");
    CHECK(waitForChange(w, kLimit).has_value());
    // A file that appears (an include created after a failed load) is a change too.
    w.setFiles({a, dir.file("new.lua")});
    dir.write("new.lua", "n");
    CHECK(waitForChange(w, kLimit).has_value());
}

TEST_CASE("stop() and the destructor end the thread promptly") {
    TempDir dir;
    const auto start = Clock::now();
    {
        FileWatcher w(std::chrono::milliseconds(1000));
        w.start({dir.write("a.lua", "a")});
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    CHECK(Clock::now() - start < std::chrono::milliseconds(500));
}
