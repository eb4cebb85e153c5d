// Helpers shared by the scene-layer tests.
#pragma once

#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "SceneLoader.h"

namespace sph::script::test {

// A fresh folder under the system temp directory, removed with everything in it.
class TempDir {
public:
    TempDir() {
        static std::atomic<int> counter{0};
        path_ = std::filesystem::temp_directory_path() /
                ("sphsim-script-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    std::string file(const std::string& name) const { return (path_ / name).string(); }
    std::string write(const std::string& name, const std::string& text) const {
        const std::string p = file(name);
        std::filesystem::create_directories(std::filesystem::path(p).parent_path());
        std::ofstream(p, std::ios::binary) << text;
        return p;
    }

private:
    std::filesystem::path path_;
};

// The error of loading source as "test.lua"; fails the test if it loads.
inline ScriptError loadError(const std::string& source, const Overrides& overrides = {},
                             const LoadOptions& options = {}) {
    try {
        loadSceneFromString(source, "test.lua", overrides, options);
    } catch (const ScriptError& e) {
        return e;
    }
    FAIL("the scene loaded, but an error was expected");
    return ScriptError("", 0, "");
}

}  // namespace sph::script::test
