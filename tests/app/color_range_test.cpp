// Colour ranges: one per colour mode, automatic ones from robust percentiles smoothed over
// frames, and a legend that states the range the colours were made with.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "AppTestUtil.h"
#include "AutoRange.h"
#include "Legend.h"
#include "Simulation.h"

using sph::ColorBy;
using sph::app::AutoRange;

TEST_CASE("automatic range: percentiles ignore outliers and non-finite values") {
    std::vector<float> v;
    for (int i = 0; i <= 1000; ++i) v.push_back(static_cast<float>(i) / 1000.0f);
    v.push_back(1e9f);
    v.push_back(-1e9f);
    v.push_back(NAN);
    const sph::ColorRange r = AutoRange::percentiles(v);
    CHECK(r.min == doctest::Approx(0.02).epsilon(0.01));
    CHECK(r.max == doctest::Approx(0.98).epsilon(0.01));
    std::vector<float> same(50, 3.0f);
    const sph::ColorRange flat = AutoRange::percentiles(same);
    CHECK(flat.max > flat.min);  // a usable range even when every value is the same
}

TEST_CASE("automatic range: it follows a jump over several frames and starts afresh for a new mode") {
    AutoRange a;
    std::vector<float> low{0.0f, 1.0f}, high{10.0f, 11.0f};
    auto lo = low;
    CHECK(a.update(ColorBy::Speed, lo).max == doctest::Approx(1.0));
    auto hi = high;
    const float first = a.update(ColorBy::Speed, hi).max;
    CHECK(first > 1.0f);
    CHECK(first < 5.0f);  // no flicker: one frame moves it part of the way
    float last = first;
    for (int k = 0; k < 40; ++k) {
        hi = high;
        last = a.update(ColorBy::Speed, hi).max;
    }
    CHECK(last == doctest::Approx(11.0).epsilon(0.01));
    lo = low;
    CHECK(a.update(ColorBy::Density, lo).max == doctest::Approx(1.0));  // another mode: no smoothing
}

TEST_CASE("dam break: density colouring spans more than half the colour map, and the legend says so") {
    using namespace apptest;
    sph::app::Simulation sim((sourceDir() / "scripts/dam_break.lua").string(),
                             {{"particles", "3000"}, {"threads", "1"}});
    // The scene fixes the speed range (for speed); density has none and is automatic.
    CHECK_FALSE(sim.renderOptions().range(ColorBy::Speed).automatic());
    REQUIRE(sim.renderOptions().range(ColorBy::Density).automatic());
    sim.renderOptions().colorBy = ColorBy::Density;
    sph::Snapshot snap;
    for (int f = 0; f < 30; ++f) {
        sim.advanceFrame();
        sim.fillSnapshot(snap);
    }
    REQUIRE(snap.scalarMax > snap.scalarMin);
    // Bins of the colour map (t = 0..1 in 16 steps) that hold at least 0.5 % of the fluid.
    std::vector<int> bins(16, 0);
    int fluid = 0;
    for (std::size_t i = 0; i < snap.scalar.size(); ++i) {
        if (snap.kind[i] != 0) continue;
        ++fluid;
        const float t = std::clamp((snap.scalar[i] - snap.scalarMin) / (snap.scalarMax - snap.scalarMin), 0.0f, 1.0f);
        ++bins[std::min(15, static_cast<int>(t * 16.0f))];
    }
    const int used = static_cast<int>(std::count_if(bins.begin(), bins.end(), [&](int b) { return b >= fluid / 200; }));
    MESSAGE("density " << snap.scalarMin << " .. " << snap.scalarMax << " kg/m^3 uses " << used << " of 16 bins");
    CHECK(used > 8);

    const sph::render::LegendInfo legend = sph::render::legendFor(snap, sim.renderOptions());
    CHECK(legend.title == "density (kg/m^3)");
    CHECK(legend.min == snap.scalarMin);
    CHECK(legend.max == snap.scalarMax);
    CHECK(legend.note.find("auto") != std::string::npos);

    // Speed keeps the scene's fixed range, and its legend says that range.
    sim.renderOptions().colorBy = ColorBy::Speed;
    sim.fillSnapshot(snap);
    CHECK(snap.scalarMin == 0.0f);
    CHECK(snap.scalarMax == doctest::Approx(2.0 * std::sqrt(9.8 * 1.2)).epsilon(0.01));
    CHECK(sph::render::legendFor(snap, sim.renderOptions()).note == "fixed range");

    // Vorticity is a colour mode of its own, automatic here.
    sim.renderOptions().colorBy = ColorBy::Vorticity;
    sim.fillSnapshot(snap);
    CHECK(snap.scalarName == "vorticity (1/s)");
    CHECK(snap.scalarMax > snap.scalarMin);
}
