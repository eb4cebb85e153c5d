// Shader errors name the file and carry the driver's log; a failed reload keeps the program.
#include <doctest/doctest.h>

#include <glad/gl.h>

#include <chrono>
#include <fstream>

#include "OffscreenContext.h"
#include "ParticleRenderer.h"
#include "RenderTestUtil.h"
#include "ShaderProgram.h"

using namespace sph::render;
namespace fs = std::filesystem;

namespace {

void write(const fs::path& path, const std::string& text, int secondsAhead) {
    { std::ofstream(path) << text; }
    // Modification times can be coarse; moving them on makes the change unmistakable.
    fs::last_write_time(path, fs::file_time_type::clock::now() + std::chrono::seconds(secondsAhead));
}

void copyShaders(const fs::path& to) {
    for (const char* name : {"particle.vert", "particle.frag", "box.vert", "box.frag", "solid.vert", "solid.frag"})
        fs::copy_file(rtest::shaderDir() / name, to / name);
}

const char* kVert = "#version 330 core\nlayout(location = 0) in vec3 p;\nvoid main() { gl_Position = vec4(p, 1.0); }\n";
const char* kFrag = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n";
const char* kBrokenFrag = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0) }\n";  // no ';'

}  // namespace

TEST_CASE("a shader that does not compile is reported with its file name") {
    OffscreenContext ctx(8, 8);
    rtest::TempDir dir;
    write(dir.path / "a.vert", kVert, 0);
    write(dir.path / "bad.frag", kBrokenFrag, 0);
    try {
        ShaderProgram program(dir.path, "a.vert", "bad.frag");
        FAIL("expected a ShaderError");
    } catch (const ShaderError& e) {
        const std::string what = e.what();
        CHECK(what.find("bad.frag") != std::string::npos);
        CHECK(what.find("compile error") != std::string::npos);
        CHECK(what.size() > (dir.path / "bad.frag").string().size() + 20);  // the driver's log follows
    }
    CHECK_THROWS_WITH_AS(ShaderProgram(dir.path, "a.vert", "missing.frag"), doctest::Contains("missing.frag"),
                         ShaderError);
}

TEST_CASE("reloading keeps the old program when the new source fails") {
    OffscreenContext ctx(8, 8);
    rtest::TempDir dir;
    write(dir.path / "a.vert", kVert, 0);
    write(dir.path / "a.frag", kFrag, 0);
    ShaderProgram program(dir.path, "a.vert", "a.frag");
    const unsigned original = program.id();
    CHECK(glIsProgram(original));
    CHECK_FALSE(program.reloadIfChanged());  // nothing changed
    CHECK(program.lastError().empty());

    write(dir.path / "a.frag", kBrokenFrag, 5);
    CHECK_FALSE(program.reloadIfChanged());
    CHECK(program.lastError().find("a.frag") != std::string::npos);
    CHECK(program.id() == original);
    CHECK(glIsProgram(original));
    CHECK_FALSE(program.reloadIfChanged());  // not retried until the file changes again
    CHECK_FALSE(program.lastError().empty());

    write(dir.path / "a.frag", kFrag, 10);
    CHECK(program.reloadIfChanged());
    CHECK(program.lastError().empty());
    CHECK(glIsProgram(program.id()));
}

TEST_CASE("the particle renderer keeps drawing with its old shaders after a bad edit") {
    constexpr int W = 96, H = 64;
    OffscreenContext ctx(W, H);
    rtest::TempDir dir;
    copyShaders(dir.path);
    ParticleRenderer renderer(dir.path);
    const auto s = rtest::snapshot({{0.0f, 0.0f, 0.0f}}, {0.5f}, 0.5f);
    const auto o = rtest::plainOptions(W, H);
    renderer.upload(s);
    renderer.draw(Camera(o.camera), o, W, H);
    const auto before = ctx.readRgba();

    write(dir.path / "particle.frag", "#version 330 core\nvoid main() { nonsense; }\n", 5);
    CHECK_FALSE(renderer.reloadShaders());
    CHECK(renderer.shaderErrors().find("particle.frag") != std::string::npos);
    renderer.draw(Camera(o.camera), o, W, H);
    CHECK(ctx.readRgba() == before);
}
