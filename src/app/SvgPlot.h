// A minimal SVG line and scatter plot, written by hand: the report's figures need axes, ticks,
// points, lines and labels, and nothing a plotting library would add is worth a dependency.
#pragma once

#include <string>
#include <vector>

namespace sph::app {

struct PlotSeries {
    std::string label;
    std::vector<double> x, y;
    std::string color = "#1f77b4";
    bool line = false;      // joined by a polyline
    bool markers = true;    // a circle at each point
    double markerRadius = 3.5;
    std::vector<std::string> pointLabels{};  // optional text next to each point
};

struct Plot {
    std::string title, xLabel, yLabel;
    bool logX = false, logY = false;
    std::vector<PlotSeries> series{};
    int width = 760, height = 480;
};

// The SVG document; non-finite points (and non-positive ones on a log axis) are skipped.
std::string renderSvg(const Plot& plot);
// Writes renderSvg(plot); throws std::runtime_error naming the path on failure.
void writeSvg(const std::string& path, const Plot& plot);

}  // namespace sph::app
