// The sandbox: what a scene may not do, the instruction and memory limits, and include().
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>

#include "LuaState.h"
#include "SceneLoader.h"
#include "TestUtil.h"

using namespace sph::script;
using sph::script::test::loadError;
using sph::script::test::TempDir;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Runs a chunk that asserts things about its environment; a failed assert is a ScriptError.
void runChecks(const std::string& source) {
    LuaState state;
    state.runString(source, "checks.lua");
}

}  // namespace

TEST_CASE("dangerous functions are not there") {
    CHECK_NOTHROW(runChecks(R"(
assert(io == nil, "io")
assert(os.execute == nil and os.exit == nil and os.remove == nil and os.rename == nil, "os")
assert(os.getenv == nil and os.tmpname == nil and os.setlocale == nil, "os")
assert(type(os.clock()) == "number" and type(os.time()) == "number" and type(os.date()) == "string")
assert(require == nil and package == nil, "package")
assert(debug == nil, "debug")
assert(dofile == nil and loadfile == nil, "dofile")
assert(string.dump == nil, "dump")
assert(coroutine == nil, "coroutine")
assert(string.format("%d", 3) == "3" and table.concat({1, 2}, ",") == "1,2" and math.pi > 3 and utf8.char(65) == "A")
)"));
    CHECK_THROWS_WITH_AS(runChecks("os.execute('true')"), doctest::Contains("attempt to call a nil value (field 'execute')"), ScriptError);
    CHECK_THROWS_WITH_AS(runChecks("io.open('/etc/passwd')"), doctest::Contains("attempt to index a nil value (global 'io')"), ScriptError);
    CHECK_THROWS_WITH_AS(runChecks("require('os')"), doctest::Contains("attempt to call a nil value (global 'require')"), ScriptError);
    CHECK_THROWS_WITH_AS(runChecks("package.loadlib('libc.so.6', 'system')"), doctest::Contains("global 'package'"), ScriptError);
    CHECK_THROWS_WITH_AS(runChecks("dofile('/etc/passwd')"), doctest::Contains("global 'dofile'"), ScriptError);
}

TEST_CASE("load accepts text but no binary chunks") {
    CHECK_NOTHROW(runChecks(R"(
local f = assert(load("return 1 + 1"))
assert(f() == 2)
local g, err = load("\27Lua\84\0\25\147\13\10\26\10\4\8\8")
assert(g == nil and err:find("binary"), err)
local h, err2 = load("\27Lua", "x", "b")
assert(h == nil and err2:find("binary"), err2)
local env = {}
assert(load("y = 5", "c", "bt", env))()
assert(env.y == 5 and y == nil)
)"));
}

TEST_CASE("a runaway loop at load time is stopped") {
    LoadOptions options;
    options.limits.loadInstructions = 2'000'000;
    const auto start = std::chrono::steady_clock::now();
    const ScriptError e = loadError("local x = 0\nwhile true do\n  x = x + 1\nend\nscene {}", {}, options);
    CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(2));
    CHECK(e.file() == "test.lua");
    CHECK(e.line() >= 2);
    CHECK(e.line() <= 4);
    CHECK(e.message() == "instruction limit of 2000000 exceeded (runaway loop?)");

    // The default budget applies too.
    const ScriptError d = loadError("while true do end");
    CHECK(contains(d.what(), "test.lua:1: instruction limit of 100000000 exceeded (runaway loop?)"));

    // pcall cannot catch the limit and carry on with a fresh budget.
    const ScriptError p = loadError("while true do pcall(function() while true do end end) end", {}, options);
    CHECK(contains(p.message(), "instruction limit"));
}

TEST_CASE("a runaway loop in a motion function is stopped with the smaller budget") {
    LoadOptions options;
    options.limits.callInstructions = 100'000;
    const LoadedScene s = loadSceneFromString(R"(scene { obstacles = {
  box { name = "spin", min = {0,0,0}, max = {1,1,1},
        motion = function(t)
          while t > 1 do end
          return {0, 0, 0}
        end } } })", "m.lua", {}, options);
    CHECK(s.desc.obstacles[0].motion(0.5).position == glm::vec3(0.0f));
    CHECK_THROWS_WITH_AS(s.desc.obstacles[0].motion(2.0),
                         "m.lua:4: motion of 'spin' at t = 2: instruction limit of 100000 exceeded (runaway loop?)",
                         ScriptError);
    // The state is usable after the error.
    CHECK(s.desc.obstacles[0].motion(0.25).position == glm::vec3(0.0f));
}

TEST_CASE("the memory cap stops a scene that allocates without end") {
    LoadOptions options;
    options.limits.memoryBytes = 16u << 20;
    const ScriptError e = loadError("local t = {}\nfor i = 1, 1e9 do t[i] = string.rep('x', 100) .. i end", {}, options);
    CHECK(contains(e.message(), "memory limit of 16 MiB exceeded"));
    CHECK(e.file() == "test.lua");
}

TEST_CASE("include() runs files relative to the including file and records them") {
    TempDir dir;
    dir.write("lib/tank.lua", "local sizes = include('sizes.lua')\nreturn { size = sizes.w * 2 }\n");
    dir.write("lib/sizes.lua", "return { w = 1.5 }\n");
    const std::string main = dir.write("scene.lua", R"(
local tank = include("lib/tank.lua")
scene { domain = { min = {0, 0, 0}, max = {tank.size, 1, 1} } }
)");
    const LoadedScene s = loadScene(main);
    CHECK(s.desc.planes[1].offset == doctest::Approx(-3.0));
    REQUIRE(s.files.size() == 3);
    CHECK(s.files[0] == main);
    CHECK(s.files[1] == dir.file("lib/tank.lua"));
    CHECK(s.files[2] == dir.file("lib/sizes.lua"));
}

TEST_CASE("errors inside included files name the included file and a failed load still lists the files") {
    TempDir dir;
    dir.write("bad.lua", "local a = 1\nlocal b = a .. {}\n");
    dir.write("cycle.lua", "include('scene2.lua')\n");
    const std::string main = dir.write("scene.lua", "include('bad.lua')\nscene {}\n");
    try {
        loadScene(main);
        FAIL("expected an error");
    } catch (const ScriptError& e) {
        CHECK(e.file() == dir.file("bad.lua"));
        CHECK(e.line() == 2);
        CHECK(e.files().size() == 2);
    }
    const std::string missing = dir.write("missing.lua", "\ninclude('nowhere.lua')\nscene {}\n");
    try {
        loadScene(missing);
        FAIL("expected an error");
    } catch (const ScriptError& e) {
        CHECK(e.line() == 2);
        CHECK(contains(e.message(), "cannot read"));
        CHECK(std::find(e.files().begin(), e.files().end(), dir.file("nowhere.lua")) != e.files().end());
    }
    const std::string scene2 = dir.write("scene2.lua", "include('cycle.lua')\nscene {}\n");
    CHECK_THROWS_WITH_AS(loadScene(scene2), doctest::Contains("include cycle"), ScriptError);
}

TEST_CASE("block{} lines are reported from included files") {
    TempDir dir;
    dir.write("blocks.lua", "return {\n  block { min = {0,0,0}, max = {1,1,1}, count = 0 },\n}\n");
    const std::string main = dir.write("scene.lua", "scene { fluid = include('blocks.lua') }\n");
    try {
        loadScene(main);
        FAIL("expected an error");
    } catch (const ScriptError& e) {
        CHECK(e.file() == dir.file("blocks.lua"));
        CHECK(e.line() == 2);
    }
}

TEST_CASE("include() only works while the scene loads") {
    const LoadedScene s = loadSceneFromString(R"(scene { obstacles = {
  box { min = {0,0,0}, max = {1,1,1},
        motion = function(t) if t > 1 then include("x.lua") end return {0, 0, 0} end } } })", "m.lua");
    CHECK_THROWS_WITH_AS(s.desc.obstacles[0].motion(2.0), doctest::Contains("only be used while the scene loads"), ScriptError);
}
