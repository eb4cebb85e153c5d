#include "SvgPlot.h"
#include "OutputFile.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <fmt/core.h>

namespace sph::app {

namespace {

std::string escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '<') out += "&lt;";
        else if (c == '>') out += "&gt;";
        else if (c == '&') out += "&amp;";
        else out += c;
    }
    return out;
}

struct Axis {
    double lo = 0, hi = 1;
    bool log = false;
    double map(double v) const {  // to [0, 1]
        if (log) return (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
        return (v - lo) / (hi - lo);
    }
    bool usable(double v) const { return std::isfinite(v) && (!log || v > 0); }
    std::vector<double> ticks() const {
        std::vector<double> t;
        if (log) {
            for (double d = std::pow(10.0, std::floor(std::log10(lo))); d <= hi * 1.0001; d *= 10)
                for (double m : {1.0, 2.0, 5.0})
                    if (m * d >= lo * 0.9999 && m * d <= hi * 1.0001) t.push_back(m * d);
            return t;
        }
        const double raw = (hi - lo) / 6.0;
        const double mag = std::pow(10.0, std::floor(std::log10(raw)));
        const double step = raw / mag < 2 ? 2 * mag : raw / mag < 5 ? 5 * mag : 10 * mag;
        for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(std::abs(v) < 1e-12 * step ? 0 : v);
        return t;
    }
};

Axis fit(const std::vector<PlotSeries>& series, bool useX, bool log) {
    Axis a;
    a.log = log;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& s : series)
        for (double v : useX ? s.x : s.y)
            if (a.usable(v)) { lo = std::min(lo, v); hi = std::max(hi, v); }
    if (!std::isfinite(lo)) { lo = log ? 1 : 0; hi = log ? 10 : 1; }
    if (log) {
        lo = std::pow(10.0, std::floor(std::log10(lo) * 4) / 4);
        hi = std::pow(10.0, std::ceil(std::log10(hi) * 4) / 4);
        if (hi <= lo) hi = lo * 10;
    } else {
        const double pad = hi > lo ? 0.05 * (hi - lo) : 0.5;
        lo -= pad;
        hi += pad;
    }
    a.lo = lo;
    a.hi = hi;
    return a;
}

// Text extents are estimated, not measured: a sans-serif character is about 0.6 em wide.
double textWidth(const std::string& text, double fontSize) { return 0.6 * fontSize * static_cast<double>(text.size()); }

struct Box {
    double x0, y0, x1, y1;
    double overlap(const Box& o) const {
        const double w = std::min(x1, o.x1) - std::max(x0, o.x0), h = std::min(y1, o.y1) - std::max(y0, o.y0);
        return w > 0 && h > 0 ? w * h : 0.0;
    }
};

// A polyline of many more points than pixel columns (a 1 kHz probe over 6 s) is drawn the same
// from the first, lowest, highest and last point of each run of points within one column.
std::vector<std::pair<double, double>> decimated(const std::vector<std::pair<double, double>>& pts) {
    if (pts.size() < 64) return pts;
    std::vector<std::pair<double, double>> out;
    std::size_t k = 0;
    while (k < pts.size()) {
        const double column = std::floor(pts[k].first);
        std::size_t e = k, lo = k, hi = k;
        while (e < pts.size() && std::floor(pts[e].first) == column) {
            if (pts[e].second < pts[lo].second) lo = e;
            if (pts[e].second > pts[hi].second) hi = e;
            ++e;
        }
        std::size_t keep[4] = {k, std::min(lo, hi), std::max(lo, hi), e - 1};
        for (int a = 0; a < 4; ++a)
            if (a == 0 || keep[a] != keep[a - 1]) out.push_back(pts[keep[a]]);
        k = e;
    }
    return out;
}

}  // namespace

std::string renderSvg(const Plot& plot) {
    // The plot area keeps its size; the legend's column grows with its longest label, and the
    // document with it, so no label is cut at the right edge.
    constexpr double kLegendFont = 12, kPointFont = 9;
    double legendText = 0;
    for (const auto& ser : plot.series) legendText = std::max(legendText, textWidth(ser.label, kLegendFont));
    const double left = 80, top = 40, bottom = 60;
    const double pw = plot.width - left - 200, ph = plot.height - top - bottom;
    const double right = std::max(60.0, 30 + legendText + 12);
    const double W = left + pw + right, H = plot.height;
    const Axis ax = fit(plot.series, true, plot.logX), ay = fit(plot.series, false, plot.logY);
    auto X = [&](double v) { return left + ax.map(v) * pw; };
    auto Y = [&](double v) { return top + (1.0 - ay.map(v)) * ph; };
    std::string s = fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" "
        "font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
        W, H);
    s += fmt::format("<text x=\"{}\" y=\"22\" font-size=\"15\" text-anchor=\"middle\">{}</text>\n", left + pw / 2,
                     escape(plot.title));
    s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n", left, top,
                     pw, ph);
    for (double t : ax.ticks()) {
        s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#ddd\"/>\n", X(t), top, top + ph);
        s += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{:g}</text>\n", X(t), top + ph + 16, t);
    }
    for (double t : ay.ticks()) {
        s += fmt::format("<line x1=\"{1}\" y1=\"{0:.1f}\" x2=\"{2}\" y2=\"{0:.1f}\" stroke=\"#ddd\"/>\n", Y(t), left, left + pw);
        s += fmt::format("<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\">{:g}</text>\n", left - 6, Y(t) + 4, t);
    }
    s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", left + pw / 2, H - 15, escape(plot.xLabel));
    s += fmt::format("<text transform=\"translate(18,{}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n", top + ph / 2,
                     escape(plot.yLabel));
    // Point labels are placed one by one at the first of a few spots around their point that
    // overlaps no label placed before (else the spot that overlaps least); one moved away from
    // its point gets a thin leader line.
    std::vector<Box> placed;
    auto placeLabel = [&](double px, double py, const std::string& text) {
        const double w = textWidth(text, kPointFont), h = kPointFont + 1;
        const double offsets[][2] = {{5, -4}, {5, 12}, {-5 - w, -4}, {-5 - w, 12}, {5, -16}, {5, 24},
                                     {-5 - w, -16}, {-5 - w, 24}, {5, -28}, {5, 36}, {-5 - w, -28}, {-5 - w, 36}};
        double best = std::numeric_limits<double>::infinity();
        Box chosen{};
        double bx = 0, by = 0;
        for (const auto& o : offsets) {
            const double x = px + o[0], y = py + o[1];
            const Box b{x, y - kPointFont, x + w, y - kPointFont + h};
            double cost = 0;
            for (const Box& q : placed) cost += b.overlap(q);
            if (b.x0 < left || b.x1 > left + pw || b.y0 < top || b.y1 > top + ph) cost += 0.5 * w * h;  // outside the frame
            if (cost < best) { best = cost; chosen = b; bx = x; by = y; }
            if (cost == 0) break;
        }
        placed.push_back(chosen);
        std::string out;
        if (std::abs(by - (py - 4)) > 1 || bx < px) {
            const double lx = std::clamp(px, chosen.x0, chosen.x1), ly = std::clamp(py, chosen.y0, chosen.y1);
            out += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#aaa\" stroke-width=\"0.6\"/>\n",
                               px, py, lx, ly);
        }
        out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"9\" fill=\"#444\">{}</text>\n", bx, by, escape(text));
        return out;
    };
    int legend = 0;
    for (const auto& ser : plot.series) {
        std::vector<std::pair<double, double>> line;
        for (std::size_t k = 0; k < ser.x.size() && k < ser.y.size(); ++k) {
            if (!ax.usable(ser.x[k]) || !ay.usable(ser.y[k])) continue;
            const double px = X(ser.x[k]), py = Y(ser.y[k]);
            line.emplace_back(px, py);
            if (ser.markers)
                s += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{}\" fill=\"{}\" fill-opacity=\"0.8\"/>\n", px, py,
                                 ser.markerRadius, ser.color);
            if (k < ser.pointLabels.size() && !ser.pointLabels[k].empty()) s += placeLabel(px, py, ser.pointLabels[k]);
        }
        if (ser.line && !line.empty()) {
            std::string poly;
            for (const auto& [px, py] : decimated(line)) poly += fmt::format("{:.1f},{:.1f} ", px, py);
            s += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.8\"/>\n", poly, ser.color);
        }
        const double ly = top + 10 + 18 * legend++;
        s += fmt::format("<rect x=\"{}\" y=\"{:.1f}\" width=\"12\" height=\"12\" fill=\"{}\"/>\n", left + pw + 12, ly - 10, ser.color);
        s += fmt::format("<text x=\"{}\" y=\"{:.1f}\">{}</text>\n", left + pw + 30, ly, escape(ser.label));
    }
    s += "</svg>\n";
    return s;
}

void writeSvg(const std::string& path, const Plot& plot) {
    sph::writeFileAtomically(path, renderSvg(plot));
}

}  // namespace sph::app
