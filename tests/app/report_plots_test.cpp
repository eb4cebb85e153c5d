// The report's plots as a reader sees them, redrawn with `sphsim report --plots-only` from the
// committed report's files: the speed-against-error plot on log axes with numbered points whose
// labels never overlap and a key, and the MARIN probes as one small panel each, measured and
// simulated drawn in two different styles.
#include <doctest/doctest.h>

#include <regex>
#include <string>
#include <vector>

#include "AppTestUtil.h"

using apptest::TempDir;
namespace fs = std::filesystem;

namespace {

struct Text {
    double x, y;
    std::string attrs, body;
};

std::vector<Text> texts(const std::string& svg) {
    std::vector<Text> out;
    const std::regex re("<text ([^>]*)>([^<]*)</text>");
    const std::regex xr("x=\"([-0-9.e]+)\""), yr("y=\"([-0-9.e]+)\"");
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) {
        const std::string attrs = (*it)[1].str();
        std::smatch mx, my;
        if (!std::regex_search(attrs, mx, xr) || !std::regex_search(attrs, my, yr)) continue;
        out.push_back({std::stod(mx[1].str()), std::stod(my[1].str()), attrs, (*it)[2].str()});
    }
    return out;
}

int count(const std::string& text, const std::string& what) {
    int n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

}  // namespace

TEST_CASE("report --plots-only redraws the committed report's plots legibly") {
    TempDir dir("plots");
    const fs::path report = apptest::sourceDir() / "docs" / "report";
    fs::copy_file(report / "table.csv", dir / "table.csv");
    // A short MARIN probe file in the layout the case writes (time, then one column a probe).
    {
        std::string probes = "time,H1,H2,H3,H4,P1,P3,P5,P7\n";
        for (int k = 0; k <= 1000; ++k) {
            const double t = k * 0.001;
            probes += std::to_string(t) + ",0.01,0.02,0.03," + std::to_string(0.55 - 0.1 * t) + ",1000,800,0,0\n";
        }
        apptest::writeFile(dir / "marin_probes.csv", probes);
        apptest::writeFile(dir / "marin.md", "## MARIN\n\nSolver dfsph, particle spacing 0.05 m, 9 water particles.\n");
    }
    apptest::Process p({"report", "--plots-only", "--out", dir.path.string()}, dir / "out.txt", dir / "err.txt");
    REQUIRE(p.wait(std::chrono::milliseconds(60000)) == 0);

    SUBCASE("speed against error: log axes, one numbered point a setting, no two labels overlap, a key") {
        const std::string svg = apptest::readFile(dir / "speed_vs_error.svg");
        const auto rows = apptest::readCsv(dir / "table.csv");
        const std::size_t settings = rows.size() - 1;
        REQUIRE(settings >= 10);
        std::vector<Text> labels, keys;
        for (const Text& t : texts(svg)) {
            if (t.attrs.find("font-size=\"9\"") != std::string::npos) labels.push_back(t);
            if (t.attrs.find("fill=\"#222\"") != std::string::npos) keys.push_back(t);
        }
        // Settings at the same point share a label ("14,17"): every number appears once.
        std::vector<int> seen(settings + 1, 0);
        for (const Text& t : labels) {
            std::size_t at = 0;
            while (at < t.body.size()) {
                const std::size_t comma = t.body.find(',', at);
                const int n = std::stoi(t.body.substr(at, comma - at));
                REQUIRE(n >= 1);
                REQUIRE(n <= static_cast<int>(settings));
                ++seen[n];
                at = comma == std::string::npos ? t.body.size() : comma + 1;
            }
        }
        for (std::size_t n = 1; n <= settings; ++n) CHECK_MESSAGE(seen[n] == 1, "point " << n);
        for (std::size_t a = 0; a < labels.size(); ++a)
            for (std::size_t b = a + 1; b < labels.size(); ++b) {
                const double wa = 0.6 * 9 * labels[a].body.size(), wb = 0.6 * 9 * labels[b].body.size();
                const bool apartX = labels[a].x + wa <= labels[b].x || labels[b].x + wb <= labels[a].x;
                const bool apartY = labels[a].y <= labels[b].y - 10 || labels[b].y <= labels[a].y - 10;
                CHECK_MESSAGE((apartX || apartY), labels[a].body << " overlaps " << labels[b].body);
            }
        // The key names each setting by its number.
        REQUIRE(keys.size() == settings);
        CHECK(keys[0].body.find(" 1  water res") == 0);
        // Both axes are logarithmic: ticks of 1, 2, 5 a decade.
        int decadeTicks = 0;
        for (const Text& t : texts(svg))
            if (t.body == "0.01" || t.body == "0.1" || t.body == "1" || t.body == "10") ++decadeTicks;
        CHECK(decadeTicks >= 3);
    }

    SUBCASE("MARIN heights and pressures: four panels each, measured and simulated in two styles") {
        for (const char* file : {"marin_heights.svg", "marin_pressures.svg"}) {
            const std::string svg = apptest::readFile(dir / file);
            CHECK_MESSAGE(count(svg, "<svg ") == 5, file);  // the figure and its four panels
            // Each panel: a broad light measured line and a thin dark simulated one.
            CHECK(count(svg, "stroke=\"#b0b0b0\" stroke-width=\"3.5\"") == 5);  // four lines and the legend's sample
            CHECK(count(svg, "stroke=\"#c0392b\" stroke-width=\"1.2\"") == 5);
            CHECK(svg.find("sphsim (dfsph, spacing 0.05 m)") != std::string::npos);
        }
        const std::string heights = apptest::readFile(dir / "marin_heights.svg");
        for (const char* h : {"H1 height", "H2 height", "H3 height", "H4 height"}) CHECK(heights.find(h) != std::string::npos);
    }
}

TEST_CASE("report --plots-only says so when there is nothing to redraw") {
    TempDir dir("plots-empty");
    apptest::Process p({"report", "--plots-only", "--out", dir.path.string()}, dir / "out.txt", dir / "err.txt");
    CHECK(p.wait(std::chrono::milliseconds(20000)) == 2);
    CHECK(apptest::readFile(dir / "err.txt").find("neither table.csv nor marin_probes.csv") != std::string::npos);
}
