#include "HeadlessRun.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/core.h>

#include "Export.h"
#include "FrameRecord.h"
#include "HeadlessRenderer.h"
#include "ImageWriter.h"
#include "OffscreenContext.h"
#include "Progress.h"
#include "Stopwatch.h"
#include "Simulation.h"

namespace sph::app {

render::Image renderFrame(const Simulation& sim, render::HeadlessRenderer& renderer, Snapshot& snapshot,
                          FrameRecord& rec) {
    const auto t0 = Clock::now();
    sim.fillSnapshot(snapshot);
    const double fillMs = msSince(t0);
    render::FrameTimings timings;
    render::Image image = renderer.render(snapshot, sim.renderOptions(), &timings);
    rec.graphicsUpdateMs = fillMs + 1000.0 * timings.uploadSeconds;
    rec.drawMs = 1000.0 * timings.drawSeconds;
    return image;
}

int runHeadless(const RunOptions& opt) {
    std::unique_ptr<Simulation> sim = Simulation::open(opt.scene, opt.sets, opt.watch, opt.probesFile);
    if (!sim) return kExitBadInput;
    const int frames = opt.frames >= 0 ? opt.frames : sim->scene().output.frames;
    const auto format = parseExportFormat(opt.exportFormat);
    const bool render = !opt.noRender;
    if (opt.pngEvery > 0 || opt.exportEvery > 0) std::filesystem::create_directories(opt.outDir);

    std::unique_ptr<StatsCsv> csv;
    std::unique_ptr<render::OffscreenContext> context;
    std::unique_ptr<render::HeadlessRenderer> renderer;
    try {
        if (!opt.statsFile.empty()) {
            const auto parent = std::filesystem::path(opt.statsFile).parent_path();
            if (!parent.empty()) std::filesystem::create_directories(parent);
            csv = std::make_unique<StatsCsv>(opt.statsFile);
        }
        if (render) {
            const RenderOptions& ro = sim->renderOptions();
            context = std::make_unique<render::OffscreenContext>(ro.width, ro.height);
            renderer = std::make_unique<render::HeadlessRenderer>(*context, std::filesystem::path(dataDir()) / "shaders");
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sphsim: %s\n", e.what());
        return kExitBadInput;
    }

    const Solver& solver = sim->solver();
    fmt::print(stderr, "sphsim: {} - {} fluid + {} obstacle particles, h = {:g}, spacing = {:.4g}, {} frames at {:g} fps, grid {}\n",
               sim->scene().name, solver.fluidCount(), solver.obstacleCount(), solver.params().smoothingRadius,
               solver.particleSpacing(), frames, sim->fps(), findParam("grid")->format(solver.params()));

    Progress progress(frames, sim->fps(), opt.progress);
    RunTotals totals;
    Snapshot snapshot;
    render::Image image;
    for (int f = 1; f <= frames; ++f) {
        const auto t0 = Clock::now();
        FrameRecord rec;
        try {
            rec.stats = sim->advanceFrame();
        } catch (const std::exception& e) {  // a motion function failed at run time
            progress.finish();
            std::fprintf(stderr, "sphsim: frame %d: %s\n", f, e.what());
            return kExitBadInput;
        }
        rec.fluidParticles = solver.fluidCount();
        rec.obstacleParticles = solver.obstacleCount();
        rec.reloads = sim->reloadStatus().reloads;
        if (auto why = sim->divergence(rec.stats)) {
            progress.finish();
            std::fprintf(stderr, "sphsim: the simulation failed at frame %d (t = %.4f s): %s\n", f, rec.stats.time,
                         why->c_str());
            if (csv) csv->write(rec);
            return kExitDiverged;
        }
        if (render) {
            image = renderFrame(*sim, *renderer, snapshot, rec);
            try {
                if (opt.pngEvery > 0 && f % opt.pngEvery == 0)
                    render::writePng(std::filesystem::path(opt.outDir) / fmt::format("frame_{:06d}.png", f), image.width,
                                     image.height, image.rgba);
                if (f == frames && !opt.screenshot.empty())
                    render::writePng(opt.screenshot, image.width, image.height, image.rgba);
            } catch (const std::exception& e) {
                std::fprintf(stderr, "sphsim: %s\n", e.what());
                return kExitBadInput;
            }
        }
        if (opt.exportEvery > 0 && f % opt.exportEvery == 0) {
            const auto path = std::filesystem::path(opt.outDir) / fmt::format("particles_{:06d}.{}", f, extension(*format));
            exportParticles(path.string(), *format, solver.particles(), solver.time());
        }
        rec.totalMs = msSince(t0);
        if (csv) csv->write(rec);
        totals.add(rec, 1.0 / sim->fps());
        progress.update(f, rec.stats.time);
    }
    progress.finish();
    if (frames > 0) printPaperTables(stdout, totals);
    if (sim->reloadStatus().reloads || sim->reloadStatus().failures)
        fmt::print("\nscene reloads applied: {}, rejected: {}\n", sim->reloadStatus().reloads, sim->reloadStatus().failures);
    return kExitOk;
}

}  // namespace sph::app
