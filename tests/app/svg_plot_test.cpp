// The report's plots stay legible as rows grow: the legend column fits its longest label, and
// point labels do not overlap each other.
#include <doctest/doctest.h>

#include <cmath>
#include <regex>
#include <string>
#include <vector>

#include "SvgPlot.h"

using namespace sph::app;

namespace {

double attribute(const std::string& element, const std::string& name) {
    const std::regex re(name + "=\"([-0-9.e]+)\"");
    std::smatch m;
    REQUIRE(std::regex_search(element, m, re));
    return std::stod(m[1].str());
}

struct Text {
    double x, y;
    std::string body;
};

std::vector<Text> texts(const std::string& svg, const std::string& marker) {
    std::vector<Text> out;
    const std::regex re("<text ([^>]*)>([^<]*)</text>");
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) {
        const std::string attrs = (*it)[1].str();
        if (attrs.find(marker) == std::string::npos) continue;
        out.push_back({attribute(attrs, "x"), attribute(attrs, "y"), (*it)[2].str()});
    }
    return out;
}

}  // namespace

TEST_CASE("the legend column fits its longest label") {
    Plot p;
    p.series.push_back({"short", {0, 1}, {0, 1}});
    const std::string longLabel = "DFSPH, tolerance 0.05 %, Courant 0.3, water's viscosity 1e-6";
    p.series.push_back({longLabel, {0, 1}, {1, 0}});
    const std::string svg = renderSvg(p);
    const double width = attribute(svg.substr(0, svg.find('>')), "width");
    bool found = false;
    for (const Text& t : texts(svg, "x=")) {
        if (t.body != longLabel) continue;
        found = true;
        // 0.6 em a character at 12 px: the whole label lies inside the document.
        CHECK(t.x + 0.6 * 12 * static_cast<double>(longLabel.size()) <= width);
    }
    CHECK(found);
    // A short legend keeps the nominal width.
    Plot q;
    q.series.push_back({"a", {0, 1}, {0, 1}});
    const std::string small = renderSvg(q);
    CHECK(attribute(small.substr(0, small.find('>')), "width") <= q.width);
}

TEST_CASE("point labels of crowded points do not overlap") {
    Plot p;
    PlotSeries s;
    s.label = "runs";
    for (int k = 0; k < 8; ++k) {  // eight points a few pixels apart along a line
        s.x.push_back(1.0 + 0.01 * k);
        s.y.push_back(1.0 + 0.01 * k);
        s.pointLabels.push_back("row " + std::to_string(k) + " c0=40");
    }
    PlotSeries spread;  // widens the axes so that the eight sit close together
    spread.label = "range";
    spread.x = {0.0, 3.0};
    spread.y = {0.0, 3.0};
    p.series = {s, spread};
    const auto labels = texts(renderSvg(p), "font-size=\"9\"");
    REQUIRE(labels.size() == 8);
    const double h = 10.0;
    int overlaps = 0;
    for (std::size_t a = 0; a < labels.size(); ++a)
        for (std::size_t b = a + 1; b < labels.size(); ++b) {
            const double wa = 0.6 * 9 * labels[a].body.size(), wb = 0.6 * 9 * labels[b].body.size();
            const bool apartX = labels[a].x + wa <= labels[b].x || labels[b].x + wb <= labels[a].x;
            const bool apartY = labels[a].y <= labels[b].y - h || labels[b].y <= labels[a].y - h;
            overlaps += !(apartX || apartY);
        }
    CHECK(overlaps == 0);
}

TEST_CASE("a long time series is drawn from a few points per pixel column, its extremes kept") {
    Plot p;
    PlotSeries s;
    s.label = "probe";
    s.line = true;
    s.markers = false;
    for (int k = 0; k < 6000; ++k) {  // 6 s at 1 kHz, with one spike
        s.x.push_back(k * 0.001);
        s.y.push_back(k == 3000 ? 10.0 : std::sin(k * 0.01));
    }
    p.series = {s};
    const std::string svg = renderSvg(p);
    const auto b = svg.find("points=\""), e = svg.find('"', b + 8);
    REQUIRE(b != std::string::npos);
    const std::string points = svg.substr(b + 8, e - b - 8);
    std::vector<double> ys;
    for (std::size_t at = 0; (at = points.find(',', at)) != std::string::npos; ++at) ys.push_back(std::stod(points.substr(at + 1)));
    CHECK(ys.size() <= 4 * 480 + 4);  // at most four a column of the 480-pixel-wide plot area
    CHECK(ys.size() >= 480);
    // The spike (the highest value: the smallest y in pixels) survives.
    double top = 1e9;
    for (double y : ys) top = std::min(top, y);
    CHECK(top == doctest::Approx(40.0 + (1.0 - (10.0 - (-1.0 - 0.55)) / (10.0 + 0.55 - (-1.0 - 0.55))) * 380.0).epsilon(0.01));
}
