#include "MarinValidation.h"
#include "OutputFile.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <fmt/core.h>

#include "Options.h"
#include "Probes.h"
#include "Solver.h"
#include "SvgPlot.h"

namespace sph::app {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Clock = std::chrono::steady_clock;

const char* const kHeights[] = {"H1", "H2", "H3", "H4"};

}  // namespace

std::string marinReferencePath() {
    return (std::filesystem::path(dataDir()) / "assets" / "reference" / "marin_kleefsman2005_spheric_test2_full.csv")
        .string();
}

MarinSeries loadMarinReference(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read the MARIN reference data '" + path + "'");
    MarinSeries out;
    std::vector<std::string> names;
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.empty() || line[0] == '#') continue;
        std::stringstream ss(line);
        std::string cell;
        std::vector<std::string> cells;
        while (std::getline(ss, cell, ',')) cells.push_back(cell);
        if (names.empty()) {
            for (std::size_t c = 1; c < cells.size(); ++c) names.push_back(cells[c].substr(0, cells[c].find('_')));
            if (names.empty()) throw std::runtime_error(path + ":" + std::to_string(lineNo) + ": no columns in the header");
            continue;
        }
        if (cells.size() != names.size() + 1)
            throw std::runtime_error(path + ":" + std::to_string(lineNo) + ": expected " + std::to_string(names.size() + 1) +
                                     " values");
        try {
            out.time.push_back(std::stod(cells[0]));
            for (std::size_t c = 0; c < names.size(); ++c) out.values[names[c]].push_back(std::stod(cells[c + 1]));
        } catch (const std::exception&) {
            throw std::runtime_error(path + ":" + std::to_string(lineNo) + ": not a number");
        }
    }
    for (const char* n : {"H1", "H2", "H3", "H4", "P1", "P3", "P5", "P7"})
        if (!out.values.count(n)) throw std::runtime_error(path + ": no column " + std::string(n));
    return out;
}

std::vector<double> resampled(const std::vector<double>& t, const std::vector<double>& v, const std::vector<double>& at) {
    std::vector<double> out;
    out.reserve(at.size());
    std::size_t k = 0;
    for (double x : at) {
        if (t.empty() || x < t.front() || x > t.back()) {
            out.push_back(kNaN);
            continue;
        }
        while (k + 1 < t.size() && t[k + 1] < x) ++k;
        if (k + 1 >= t.size()) {
            out.push_back(v.back());
            continue;
        }
        const double span = t[k + 1] - t[k];
        const double w = span > 0 ? (x - t[k]) / span : 0.0;
        out.push_back(v[k] + w * (v[k + 1] - v[k]));
    }
    return out;
}

std::vector<double> runningMean(const std::vector<double>& t, const std::vector<double>& v, double width) {
    std::vector<double> out(v.size(), kNaN);
    std::size_t lo = 0, hi = 0;
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
        while (hi < v.size() && t[hi] <= t[i] + 0.5 * width) {
            if (std::isfinite(v[hi])) { sum += v[hi]; ++n; }
            ++hi;
        }
        while (lo < hi && t[lo] < t[i] - 0.5 * width) {
            if (std::isfinite(v[lo])) { sum -= v[lo]; --n; }
            ++lo;
        }
        if (n > 0 && std::isfinite(v[i])) out[i] = sum / n;
    }
    return out;
}

MarinImpact firstImpact(const std::vector<double>& t, const std::vector<double>& filtered, double threshold) {
    MarinImpact m{kNaN, kNaN};
    for (std::size_t i = 0; i < t.size() && t[i] <= kMarinImpactWindow; ++i) {
        if (!std::isfinite(filtered[i])) continue;
        if (std::isnan(m.peak) || filtered[i] > m.peak) m.peak = filtered[i];
        if (std::isnan(m.arrival) && filtered[i] >= threshold) m.arrival = t[i];
    }
    return m;
}

MarinResult runMarin(const std::string& scene, const script::Overrides& sets, const MarinSeries& ref) {
    const script::LoadedScene loaded = script::loadScene(scene, sets);
    Solver solver(loaded.desc);
    MarinResult r;
    r.solver = findParam("solver")->format(solver.params());
    r.spacing = solver.particleSpacing();
    r.cost.particles = solver.fluidCount();
    ProbeRecorder probes(loaded.desc.probes, loaded.desc.probeRate);
    const int frames = loaded.desc.output.frames;
    const double fps = loaded.desc.output.fps;
    double wall = 0.0;
    for (int f = 1; f <= frames; ++f) {
        const auto t0 = Clock::now();
        const FrameStats st = solver.advanceTo(f / fps, [&] { probes.poll(solver); });
        probes.poll(solver);
        wall += std::chrono::duration<double>(Clock::now() - t0).count();
        r.cost.steps += st.steps;
        if (auto why = solver.divergence(st.last)) {
            r.cost.failure = "frame " + std::to_string(f) + ": " + *why;
            break;
        }
    }
    r.cost.wallSeconds = wall;
    r.cost.simulatedSeconds = solver.time();

    r.sim.time = probes.times();
    for (std::size_t c = 0; c < probes.columns().size(); ++c) r.sim.values[probes.columns()[c]] = probes.values(c);

    // Heights: RMS over the experiment's samples within the run.
    const double tEnd = std::min(kMarinHeightWindow, r.cost.simulatedSeconds);
    std::vector<double> at;
    for (double t : ref.time)
        if (t <= tEnd) at.push_back(t);
    for (const char* h : kHeights) {
        if (!r.sim.values.count(h)) { r.heightRms[h] = kNaN; continue; }
        const auto sim = resampled(r.sim.time, r.sim.values[h], at);
        double sum = 0.0;
        std::size_t n = 0;
        for (std::size_t i = 0; i < at.size(); ++i)
            if (std::isfinite(sim[i])) { sum += std::pow(sim[i] - ref.values.at(h)[i], 2); ++n; }
        r.heightRms[h] = n ? std::sqrt(sum / n) : kNaN;
    }

    // P1's first impact, both signals on the experiment's time points and filtered alike.
    std::vector<double> tp, pExp;
    for (std::size_t i = 0; i < ref.time.size() && ref.time[i] <= std::min(kMarinImpactWindow + 0.1, r.cost.simulatedSeconds); ++i) {
        tp.push_back(ref.time[i]);
        pExp.push_back(ref.values.at("P1")[i]);
    }
    const auto expFiltered = runningMean(tp, pExp, kMarinFilterSeconds);
    const MarinImpact e = firstImpact(tp, expFiltered, std::numeric_limits<double>::infinity());
    r.p1Exp = firstImpact(tp, expFiltered, 0.5 * e.peak);
    if (r.sim.values.count("P1")) {
        const auto simFiltered = runningMean(tp, resampled(r.sim.time, r.sim.values["P1"], tp), kMarinFilterSeconds);
        r.p1Sim = firstImpact(tp, simFiltered, 0.5 * e.peak);
    } else {
        r.p1Sim = {kNaN, kNaN};
    }
    return r;
}

void writeMarinPlots(const std::string& dir, const MarinResult& r, const MarinSeries& ref) {
    const double tEnd = std::max(r.cost.simulatedSeconds, 0.1);
    auto series = [&](const std::string& label, const std::vector<double>& t, const std::vector<double>& v,
                      const char* color, double scale) {
        PlotSeries s{label, {}, {}, color, true, false, 0.0, {}};
        for (std::size_t i = 0; i < t.size(); ++i)
            if (t[i] <= tEnd) { s.x.push_back(t[i]); s.y.push_back(v[i] * scale); }
        return s;
    };
    const char* simColor[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd"};
    const std::string what = fmt::format("{}, spacing {:.3g} m", r.solver, r.spacing);

    Plot hp{"MARIN dam break: water heights, simulation (" + what + ") against Kleefsman et al. (2005)", "t (s)",
            "water height (m)", false, false, {}, 960, 600};
    for (int k = 0; k < 4; ++k) {
        const std::string h = kHeights[k];
        hp.series.push_back(series(h + " measured", ref.time, ref.values.at(h), "#555555", 1.0));
        hp.series.back().color = k % 2 ? "#999999" : "#333333";
        if (r.sim.values.count(h)) hp.series.push_back(series(h + " simulated", r.sim.time, r.sim.values.at(h), simColor[k], 1.0));
    }
    writeSvg((std::filesystem::path(dir) / "marin_heights.svg").string(), hp);

    Plot pp{fmt::format("MARIN dam break: pressures on the box (both filtered: {:g} ms running mean), simulation ({}) "
                        "against experiment", 1000.0 * kMarinFilterSeconds, what),
            "t (s)", "pressure (kPa)", false, false, {}, 960, 600};
    const char* names[] = {"P1", "P3", "P5", "P7"};
    for (int k = 0; k < 4; ++k) {
        const std::string p = names[k];
        std::vector<double> te;
        std::vector<double> ve;
        for (std::size_t i = 0; i < ref.time.size() && ref.time[i] <= tEnd; ++i) {
            te.push_back(ref.time[i]);
            ve.push_back(ref.values.at(p)[i]);
        }
        pp.series.push_back(series(p + " measured", te, runningMean(te, ve, kMarinFilterSeconds), k % 2 ? "#999999" : "#333333", 1e-3));
        if (r.sim.values.count(p)) {
            const auto sim = resampled(r.sim.time, r.sim.values.at(p), te);
            pp.series.push_back(series(p + " simulated", te, runningMean(te, sim, kMarinFilterSeconds), simColor[k], 1e-3));
        }
    }
    writeSvg((std::filesystem::path(dir) / "marin_pressures.svg").string(), pp);
}

}  // namespace sph::app

namespace sph::app {

namespace {

std::string verdict(double error, double target) {
    if (!std::isfinite(error)) return "not measured";
    return std::abs(error) <= target ? "met" : fmt::format("MISSED ({:.1f}x the target)", std::abs(error) / target);
}

std::string f3(double v) { return std::isfinite(v) ? fmt::format("{:.3f}", v) : "nan"; }

}  // namespace

std::string writeMarinReport(const std::string& scene, const script::Overrides& sets, const std::string& outDir,
                             std::FILE* log) {
    namespace fs = std::filesystem;
    const MarinSeries ref = loadMarinReference(marinReferencePath());
    fmt::print(log, "\nMARIN dam break ({}): running ...\n", scene);
    std::fflush(log);
    const MarinResult r = runMarin(scene, sets, ref);
    writeMarinPlots(outDir, r, ref);

    const double wallFor6 = r.cost.simulatedSeconds > 0 ? r.cost.wallSeconds * 6.0 / r.cost.simulatedSeconds : 0.0;
    std::string setText;
    for (const auto& [k, v] : sets) setText += (setText.empty() ? "" : " ") + k + "=" + v;
    std::string md = "## MARIN dam break over a box (Kleefsman et al. 2005, SPHERIC Test 2)\n\n";
    md += fmt::format("Solver {}, particle spacing {:.4g} m, {} water particles, {} steps, {:.2f} simulated s in {:.1f} wall s "
                      "(settings: {}){}.\n\n",
                      r.solver, r.spacing, r.cost.particles, r.cost.steps, r.cost.simulatedSeconds, r.cost.wallSeconds,
                      setText.empty() ? "the scene's" : setText,
                      r.cost.failure.empty() ? "" : "; FAILED " + r.cost.failure);
    md += fmt::format("Heights: RMS over the experiment's samples in [0, {:g}] s. Pressure: P1's first impact, both "
                      "signals on the experiment's ~1 kHz time points and low-passed by the same centred running "
                      "mean of {:g} ms; the peak is the largest filtered value in [0, {:g}] s, the arrival the first "
                      "time the filtered signal reaches half the experiment's filtered peak. No time shift.\n\n",
                      std::min(kMarinHeightWindow, r.cost.simulatedSeconds), 1000.0 * kMarinFilterSeconds,
                      kMarinImpactWindow);
    md += "| measure | simulation | experiment | error | target |\n|---|---|---|---|---|\n";
    std::string csv = "measure,simulation,experiment,error,target\n";
    for (const char* h : kHeights) {
        const double e = r.heightRms.at(h);
        md += fmt::format("| {} height RMS (m) | | | {} | <= {:g} m: {} |\n", h, f3(e), kMarinHeightTarget,
                          verdict(e, kMarinHeightTarget));
        csv += fmt::format("{}_height_rms_m,,,{},{}\n", h, f3(e), kMarinHeightTarget);
    }
    md += fmt::format("| P1 arrival (s) | {} | {} | {} | +-{:g} s: {} |\n", f3(r.p1Sim.arrival), f3(r.p1Exp.arrival),
                      f3(r.arrivalError()), kMarinArrivalTarget, verdict(r.arrivalError(), kMarinArrivalTarget));
    md += fmt::format("| P1 filtered peak (Pa) | {:.0f} | {:.0f} | {:+.1f} % | +-{:g} %: {} |\n", r.p1Sim.peak, r.p1Exp.peak,
                      100.0 * r.peakError(), 100.0 * kMarinPeakTarget, verdict(r.peakError(), kMarinPeakTarget));
    md += fmt::format("| wall time for 6 simulated s (s) | {:.0f} | | | <= {:g} s on 2 threads: {} |\n", wallFor6,
                      kMarinWallTarget, wallFor6 <= kMarinWallTarget ? "met" : "MISSED");
    csv += fmt::format("P1_arrival_s,{},{},{},{}\n", f3(r.p1Sim.arrival), f3(r.p1Exp.arrival), f3(r.arrivalError()),
                       kMarinArrivalTarget);
    csv += fmt::format("P1_peak_Pa,{:.1f},{:.1f},{:.4f},{}\n", r.p1Sim.peak, r.p1Exp.peak, r.peakError(), kMarinPeakTarget);
    csv += fmt::format("wall_s_for_6_s,{:.1f},,,{}\n", wallFor6, kMarinWallTarget);
    md += "\n![heights](marin_heights.svg)\n![pressures](marin_pressures.svg)\n";

    auto write = [&](const char* name, const std::string& text) {
        sph::writeFileAtomically(fs::path(outDir) / name, text);
    };
    write("marin.md", md);
    write("marin.csv", csv);
    std::string samples = "time";
    for (const auto& [name, v] : r.sim.values) samples += "," + name;
    samples += "\n";
    for (std::size_t i = 0; i < r.sim.time.size(); ++i) {
        samples += fmt::format("{:.6f}", r.sim.time[i]);
        for (const auto& [name, v] : r.sim.values) samples += fmt::format(",{:.6g}", v[i]);
        samples += "\n";
    }
    write("marin_probes.csv", samples);
    fmt::print(log, "{}\n", md);
    return md;
}

}  // namespace sph::app
