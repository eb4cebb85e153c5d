// Scenes that do not load: each mistake gives its message at the right line.
#include <doctest/doctest.h>

#include "SceneLoader.h"
#include "TestUtil.h"

using namespace sph::script;
using sph::script::test::loadError;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("syntax error") {
    const ScriptError e = loadError("scene {\n  name = 'x'\n  fluid = {}\n}\n");  // no comma after 'x'
    CHECK(e.file() == "test.lua");
    CHECK(e.line() == 3);
    CHECK(contains(e.what(), "test.lua:3: '}' expected (to close '{' at line 1) near 'fluid'"));
}

TEST_CASE("runtime error, with and without a location") {
    const ScriptError e = loadError("local a = nil\n\nlocal b = a.x\n");
    CHECK(e.line() == 3);
    CHECK(contains(e.message(), "attempt to index"));
    const ScriptError noPlace = loadError("\nerror('plain', 0)\n");
    CHECK(noPlace.file() == "test.lua");
    CHECK(noPlace.line() == 2);
    CHECK(noPlace.message() == "plain");
    const ScriptError table = loadError("error({})\n");
    CHECK(table.line() == 1);
    CHECK(contains(table.message(), "error object is a table value"));
}

TEST_CASE("unknown keys, with a suggestion, at the key's line") {
    const ScriptError e = loadError(R"(scene {
  name = "x",
  render = {
    width = 100,
    colour_by = "speed",
  },
})");
    CHECK(std::string(e.what()) == "test.lua:5: unknown key 'colour_by' in render (did you mean 'color_by'?)");

    const ScriptError top = loadError("scene {\n  fluids = {},\n}");
    CHECK(top.line() == 2);
    CHECK(contains(top.message(), "unknown key 'fluids' in scene (did you mean 'fluid'?)"));

    const ScriptError inBlock = loadError("scene { fluid = {\n  block { min = {0,0,0}, max = {1,1,1},\n    cont = 5 } } }");
    CHECK(inBlock.line() == 3);
    CHECK(contains(inBlock.message(), "unknown key 'cont' in block (did you mean 'count'?)"));

    const ScriptError param = loadError("scene {\n params = {\n  viscosty = 1 } }");
    CHECK(param.line() == 3);
    CHECK(contains(param.message(), "did you mean 'viscosity'?"));

    const ScriptError camera = loadError("scene { render = { camera = {\n eye = {1,2,3}, fvo = 3 } } }");
    CHECK(camera.line() == 2);
    CHECK(contains(camera.message(), "in render.camera"));
}

TEST_CASE("wrong types") {
    const ScriptError e = loadError("scene { fluid = {\n  block {\n    min = {0, 0},\n    max = {1,1,1}, count = 3 } } }");
    CHECK(e.line() == 3);
    CHECK(contains(e.message(), "expected a table of 3 numbers for 'min'"));
    CHECK(contains(loadError("scene { output = { fps = 'fast' } }").message(), "expected a number for 'fps', got a string"));
    CHECK(contains(loadError("scene { render = { show_planes = 1 } }").message(), "expected true or false"));
    CHECK(contains(loadError("scene { params = { grid = 1 } }").message(), "expected one of \"hash\", \"sorted\""));
    CHECK(contains(loadError("scene { obstacles = { box { min = {0,0,0}, max = {1,1,1}, motion = 3 } } }").message(),
                   "expected a function for 'motion'"));
    CHECK(contains(loadError("scene { obstacles = { block { min = {0,0,0}, max = {1,1,1}, count = 1 } } }").message(),
                   "is a block{}; obstacles takes box{...}"));
    CHECK(contains(loadError("scene(3)").message(), "scene{...} expects a table"));
}

TEST_CASE("out-of-range values") {
    const ScriptError visc = loadError("scene {\n  params = {\n    viscosity = -1 } }");
    CHECK(visc.line() == 3);
    CHECK(contains(visc.message(), "parameter 'viscosity' = -1 is out of range"));
    const ScriptError box = loadError("scene { fluid = {\n block { min = {0,0,0}, max = {1,0,1}, count = 5 } } }");
    CHECK(box.line() == 2);
    CHECK(contains(box.message(), "max must be greater than min"));
    CHECK(contains(loadError("scene { fluid = block { min = {0,0,0}, max = {1,1,1}, count = -3 } }").message(),
                   "'count' must be at least 1"));
    CHECK(contains(loadError("scene { fluid = block { min = {0,0,0}, max = {1,1,1}, count = 3, spacing = 0.1 } }").message(),
                   "either 'count' or 'spacing'"));
    CHECK(contains(loadError("scene { fluid = block { min = {0,0,0}, max = {1,1,1} } }").message(),
                   "needs 'count'"));
    CHECK(contains(loadError("scene { output = { fps = 0 } }").message(), "'fps' must be greater than 0"));
    CHECK(contains(loadError("scene { output = { frames = -1 } }").message(), "'frames' must be 0 or more"));
    CHECK(contains(loadError("scene { render = { width = 8 } }").message(), "'width' must be within 16..16384"));
    CHECK(contains(loadError("scene { render = { mode = 'surfaces' } }").message(),
                   "'mode' must be points or surface, not 'surfaces' (did you mean 'surface'?)"));
    CHECK(contains(loadError("scene { render = { height = 20000 } }").message(), "'height' must be within 16..16384"));
    CHECK(contains(loadError("scene { params = { min_time_step = 0.5, max_time_step = 0.1 } }").message(),
                   "out of range"));
    CHECK(contains(loadError("scene { params = { min_time_step = 0.009, max_time_step = 0.008 } }").message(),
                   "'min_time_step' must be smaller than 'max_time_step'"));
}

TEST_CASE("unknown preset") {
    const ScriptError e = loadError("scene {\n  preset = 'papr' }");
    CHECK(e.line() == 2);
    CHECK(contains(e.message(), "unknown preset 'papr' (presets: paper, water) (did you mean 'paper'?)"));
    CHECK(contains(loadError("scene { spacing = 0.1 }").message(), "only with preset = \"water\""));
}

TEST_CASE("scene{} missing or called twice") {
    const ScriptError missing = loadError("local x = 1\n");
    CHECK(std::string(missing.what()) == "test.lua: the scene file never calls scene{...}");
    const ScriptError twice = loadError("scene {}\n\nscene {}\n");
    CHECK(twice.line() == 3);
    CHECK(contains(twice.message(), "scene{} is called twice (first call at test.lua:1)"));
}

TEST_CASE("--set errors") {
    const char* src = "local n = param('particles', 100, { min = 10, max = 1000 })\nscene {}\n";
    const ScriptError unknown = loadError(src, {{"foo", "1"}});
    CHECK(std::string(unknown.what()) ==
          "test.lua: unknown parameter 'foo': not a solver parameter and not declared by the scene (declared: particles)");
    CHECK(contains(loadError(src, {{"viscosty", "1"}}).message(), "(did you mean 'viscosity'?)"));
    const ScriptError notNumber = loadError(src, {{"particles", "many"}});
    CHECK(notNumber.line() == 1);
    CHECK(contains(notNumber.message(), "--set particles=many: parameter 'particles' expects a number"));
    const ScriptError range = loadError(src, {{"particles", "5"}});
    CHECK(contains(range.message(), "parameter 'particles' = 5 is out of range [10, 1000]"));
    const ScriptError solver = loadError(src, {{"viscosity", "-2"}});
    CHECK(contains(solver.what(), "test.lua: --set viscosity=-2: parameter 'viscosity' = -2 is out of range"));
    CHECK(contains(loadError(src, {{"grid", "tree"}}).message(), "must be one of hash, sorted"));
}

TEST_CASE("param() mistakes") {
    CHECK(contains(loadError("param('viscosity', 1)\nscene {}").message(), "is a solver parameter"));
    CHECK(contains(loadError("param('n', 1)\nparam('n', 2)\nscene {}").message(), "declared twice (first at test.lua:1)"));
    CHECK(contains(loadError("param('n', 50, { max = 10 })\nscene {}").message(), "default 50 of parameter 'n' is out of range"));
    CHECK(contains(loadError("param('n', 5, { maximum = 10 })\nscene {}").message(), "unknown option 'maximum' (did you mean 'max'?)"));
    const ScriptError e = loadError("\nparam('n', 'five')\nscene {}");
    CHECK(e.line() == 2);
    CHECK(contains(e.message(), "the default must be a number"));
}

TEST_CASE("broken motion functions fail at load with their line") {
    const ScriptError bad = loadError(R"(scene { obstacles = {
  box { name = "g", min = {0,0,0}, max = {1,1,1},
        motion = function(t)
          return {0, 0}
        end } } })");
    CHECK(bad.line() == 3);
    CHECK(contains(bad.message(), "motion of 'g' at t = 0: expected the displacement {dx, dy, dz}"));
    const ScriptError raising = loadError(R"(scene { obstacles = {
  box { name = "g", min = {0,0,0}, max = {1,1,1},
        motion = function(t)
          return {0, 0, nil + 1}
        end } } })");
    CHECK(raising.line() == 4);
    CHECK(contains(raising.message(), "motion of 'g' at t = 0: attempt to perform arithmetic"));
}

TEST_CASE("a motion function that fails later throws ScriptError from the call") {
    const LoadedScene s = loadSceneFromString(R"(scene { obstacles = {
  box { name = "g", min = {0,0,0}, max = {1,1,1},
        motion = function(t)
          if t > 1 then return {0, 0, 0/0} end
          if t > 0.2 then return {0, 0, 0}, {1, 2, 'x'} end
          return {0, 0, 0}
        end } } })", "m.lua");
    CHECK_THROWS_WITH_AS(s.desc.obstacles[0].motion(0.5),
                         doctest::Contains("m.lua:3: motion of 'g' at t = 0.5: expected the velocity"), ScriptError);
    CHECK_THROWS_WITH_AS(s.desc.obstacles[0].motion(2.0), doctest::Contains("expected the displacement"), ScriptError);
}
