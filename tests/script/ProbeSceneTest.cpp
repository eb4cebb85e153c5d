// Probes declared in a scene: what they read into, and each mistake at its line and key.
#include <doctest/doctest.h>

#include "SceneLoader.h"
#include "TestUtil.h"

using namespace sph::script;
using sph::script::test::loadError;

namespace {

// A tank with a box; probes is the text of the probes list.
std::string tank(const std::string& probes, const std::string& extra = "") {
    return "scene {\n"
           "  preset = 'water',\n"
           "  domain = { min = {0, 0, 0}, max = {1, 1, 0.5} },\n"
           "  fluid = { block { min = {0, 0, 0}, max = {0.3, 0.3, 0.5}, spacing = 0.05 } },\n"
           "  obstacles = { box { name = 'box', min = {0.6, 0, 0.1}, max = {0.7, 0.1, 0.4} } },\n" +
           extra + "  probes = {\n" + probes + "  },\n}\n";
}

std::string message(const std::string& probes, const std::string& extra = "") {
    return loadError(tank(probes, extra)).what();
}

}  // namespace

TEST_CASE("probes are read with their kind, position, normal and obstacle") {
    const auto s = loadSceneFromString(tank("    probe { name = 'P1', kind = 'pressure', point = {0.6, 0.05, 0.2} },\n"
                                            "    probe { name = 'floor', kind = 'pressure', point = {0.2, 0, 0.2} },\n"
                                            "    probe { kind = 'pressure', point = {0.2, 0.1, 0.2}, normal = {0, 0, 2} },\n"
                                            "    probe { name = 'H1', kind = 'height', at = {0.5, 0.25} },\n"
                                            "    probe { name = 'load', kind = 'force', obstacle = 'box' },\n"
                                            "    probe { name = 'H2', kind = 'height', at = {0.5, 0.25}, reads = 'wetted', wet_fraction = 0.3 },\n",
                                            "  probe_rate = 500,\n"),
                                       "test.lua");
    const auto& p = s.desc.probes;
    REQUIRE(p.size() == 6);
    CHECK(s.desc.probeRate == 500.0);
    CHECK(p[0].kind == sph::ProbeKind::Pressure);
    CHECK(p[0].normal == glm::vec3(-1, 0, 0));  // the box face towards the water
    CHECK(p[1].normal == glm::vec3(0, 1, 0));   // the floor
    CHECK(p[2].name == "pressure3");
    CHECK(p[2].normal == glm::vec3(0, 0, 1));
    CHECK(p[3].kind == sph::ProbeKind::Height);
    CHECK(p[3].point.x == doctest::Approx(0.5));
    CHECK(p[3].point.z == doctest::Approx(0.25));
    CHECK(p[4].kind == sph::ProbeKind::Force);
    CHECK(p[4].obstacle == 0);
    CHECK(p[4].line == 12);
    CHECK(!p[3].wetted);
    CHECK(p[5].wetted);
    CHECK(p[3].wetFraction == 0.5);
    CHECK(p[5].wetFraction == 0.3);
    CHECK(loadSceneFromString(tank(""), "test.lua").desc.probeRate == 0.0);
}

TEST_CASE("probe mistakes name the line and the key") {
    CHECK(message("    probe { name = 'F', kind = 'force',\n      obstacle = 'bx' },\n") ==
          "test.lua:8: unknown obstacle 'bx' (obstacles: box) (did you mean 'box'?)");
    CHECK(message("    probe { kind = 'pressure',\n      point = {1.5, 0.1, 0.2} },\n") ==
          "test.lua:8: the pressure probe 'pressure1' is outside the domain (beyond plane 2)");
    CHECK(message("    probe { kind = 'pressure', point = {0.65, 0.05, 0.2} },\n") ==
          "test.lua:7: the pressure probe 'pressure1' is inside the obstacle 'box' (put it on a face)");
    CHECK(message("    probe { kind = 'height', at = {0.5, -1} },\n") ==
          "test.lua:7: the height probe 'height1' is outside the domain (beyond plane 5)");
    CHECK(message("    probe { kind = 'presure', point = {0.1, 0.1, 0.1} },\n") ==
          "test.lua:7: unknown probe kind 'presure' (kinds: pressure, height, force) (did you mean 'pressure'?)");
    CHECK(message("    probe { kind = 'height', at = {0.1, 0.1}, reads = 'wet' },\n") ==
          "test.lua:7: unknown height reading 'wet' (\"surface\": the highest wet point of the line; \"wetted\": its wet "
          "length; \"volume\": the integral of the fluid fraction along it, as a resistance gauge reads aerated water) "
          "(did you mean 'wetted'?)");
    CHECK(message("    probe { kind = 'pressure', point = {0.2, 0.1, 0.2}, reads = 'wetted' },\n") ==
          "test.lua:7: 'reads' is not used by a pressure probe");
    const std::string fraction = "the height probe's 'wet_fraction' must be a number between 0 and 1 (the fluid "
                                 "fraction from which its line counts as wet; 0.5 if not given)";
    CHECK(message("    probe { kind = 'height', at = {0.1, 0.1},\n      wet_fraction = 1 },\n") == "test.lua:8: " + fraction);
    CHECK(message("    probe { kind = 'height', at = {0.1, 0.1}, wet_fraction = 0 },\n") == "test.lua:7: " + fraction);
    CHECK(message("    probe { kind = 'height', at = {0.1, 0.1}, wet_fraction = 'half' },\n") ==
          "test.lua:7: expected a number for 'wet_fraction', got a string");
    CHECK(message("    probe { kind = 'force', obstacle = 'box', wet_fraction = 0.3 },\n") ==
          "test.lua:7: 'wet_fraction' is not used by a force probe");
    CHECK(message("    probe { kind = 'height', point = {0.1, 0.1, 0.1} },\n") ==
          "test.lua:7: 'point' is not used by a height probe");
    CHECK(message("    probe { kind = 'height', at = {0.1, 0.1} },\n    probe { name = 'height1', kind = 'height', at = {0.2, 0.1} },\n") ==
          "test.lua:8: probe name 'height1' is used twice (first at line 7)");
    CHECK(message("    probe { name = 'a,b', kind = 'height', at = {0.1, 0.1} },\n").find("test.lua:7: the probe name 'a,b'") == 0);
    CHECK(message("", "  probe_rate = 0,\n") ==
          "test.lua:6: 'probe_rate' (samples per simulated second) must be greater than 0, got 0 (leave it out to sample every step)");
    CHECK(message("    probe { name = 'x' },\n") == "test.lua:7: a probe needs 'kind' = \"pressure\", \"height\" or \"force\"");
    CHECK(message("    block { min = {0, 0, 0}, max = {1, 1, 1}, count = 1 },\n").find("test.lua:7:") == 0);
}

TEST_CASE("a pressure probe on a shaped obstacle takes the shape's own surface and normal") {
    // A sphere of radius 0.15 at (0.5, 0.5, 0.25): the point on its surface towards -x, which
    // lies within the 0.1 half size a box obstacle defaults to, is on its face; its centre is
    // inside it.
    auto scene = [](const std::string& point) {
        return std::string("scene {\n"
                           "  preset = 'water',\n"
                           "  domain = { min = {0, 0, 0}, max = {1, 1, 0.5} },\n"
                           "  fluid = { block { min = {0, 0, 0}, max = {0.3, 0.3, 0.5}, spacing = 0.05 } },\n"
                           "  obstacles = { sphere { name = 'ball', position = {0.5, 0.5, 0.25}, radius = 0.15 } },\n"
                           "  probes = {\n    probe { name = 'P', kind = 'pressure', point = ") +
               point + " },\n  },\n}\n";
    };
    const auto s = loadSceneFromString(scene("{0.35, 0.5, 0.25}"), "test.lua");
    REQUIRE(s.desc.probes.size() == 1);
    const glm::vec3 n = s.desc.probes[0].normal;
    CHECK(n.x == doctest::Approx(-1.0f).epsilon(1e-4));
    CHECK(n.y == doctest::Approx(0.0f).epsilon(1e-4));
    CHECK(std::string(loadError(scene("{0.45, 0.5, 0.25}")).what()) ==
          std::string("test.lua:7: the pressure probe 'P' is inside the obstacle 'ball' (put it on a face)"));
}
