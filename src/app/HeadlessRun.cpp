#include "HeadlessRun.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <regex>

#include <fmt/core.h>

#include "Export.h"
#include "OutputPaths.h"
#include "FrameLoop.h"
#include "FrameRecord.h"
#include "HeadlessRenderer.h"
#include "ImageWriter.h"
#include "OffscreenContext.h"
#include "Progress.h"
#include "Recorder.h"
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
    rec.drawn = true;
    rec.surfacePasses = timings.surfacePasses;
    return image;
}

namespace {

namespace fs = std::filesystem;

}  // namespace

int runHeadless(const RunOptions& opt) {
    const bool render = !opt.noRender;
    if (!render && !opt.screenshot.empty())
        std::fprintf(stderr, "sphsim: --screenshot is ignored with --no-render (nothing is drawn)\n");
    if (!render && opt.pngEvery > 0)
        std::fprintf(stderr, "sphsim: --png-every is ignored with --no-render (nothing is drawn)\n");
    // The probe file is opened once every output has been checked.
    std::unique_ptr<Simulation> sim = Simulation::open(opt.scene, opt.sets, opt.watch);
    if (!sim) return kExitBadInput;
    const int frames = opt.frames >= 0 ? opt.frames : sim->scene().output.frames;
    const auto format = parseExportFormat(opt.exportFormat);

    // Every output path is checked before the run (the output policy, OutputFile.h): exit 2
    // naming it.
    sph::OutputSet outputs;
    if (auto why = claimRunOutputs(opt, sim->sceneFiles(), render, outputs)) {
        std::fprintf(stderr, "sphsim: %s\n", why->c_str());
        return kExitBadInput;
    }
    if (!opt.probesFile.empty()) {
        try {
            sim->setProbeFile(opt.probesFile);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "sphsim: --probes %s\n", e.what());
            return dynamic_cast<const WriteError*>(&e) ? kExitDiverged : kExitBadInput;
        }
    }

    std::unique_ptr<StatsCsv> csv;
    std::unique_ptr<render::OffscreenContext> context;
    std::unique_ptr<render::HeadlessRenderer> renderer;
    Recorder video;
    try {
        if (!opt.video.empty() && !render) throw std::runtime_error("--video needs rendering: drop --no-render");
        if (!opt.statsFile.empty()) {
            std::vector<std::string> names;  // a force and torque column group per obstacle
            for (const ObstacleDesc& o : sim->solver().obstacles()) names.push_back(o.name);
            csv = std::make_unique<StatsCsv>(opt.statsFile, names);
        }
    } catch (const WriteError& e) {
        std::fprintf(stderr, "sphsim: %s\n", e.what());
        return kExitDiverged;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sphsim: %s\n", e.what());
        return kExitBadInput;
    }
    try {
        if (render) {
            const RenderOptions& ro = sim->renderOptions();
            context = std::make_unique<render::OffscreenContext>(ro.width, ro.height);
            renderer = std::make_unique<render::HeadlessRenderer>(*context, std::filesystem::path(dataDir()) / "shaders");
            if (!opt.video.empty()) {
                const auto parent = std::filesystem::path(opt.video).parent_path();
                if (!parent.empty()) std::filesystem::create_directories(parent);
                video.startVideo(opt.video, ro.width & ~1, ro.height & ~1, sim->fps());  // even sizes for the encoder
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sphsim: %s\n", e.what());
        return kExitBadInput;
    }

    const Solver& solver = sim->solver();
    Progress progress(frames, sim->fps(), opt.progress);
    fmt::print(stderr, "sphsim: {} - {} fluid + {} obstacle particles, h = {:g}, spacing = {:.4g}, {} frames at {:g} fps, grid {}\n",
               sim->scene().name, solver.fluidCount(), solver.obstacleCount(), solver.params().smoothingRadius,
               solver.particleSpacing(), frames, sim->fps(), findParam("grid")->format(solver.params()));
    fmt::print(stderr, "sphsim: plan: neighbours per particle about {:.0f}, solver steps per frame about {:.0f} at the start\n",
               sim->plan().neighborsPerParticle, sim->plan().stepsPerFrame);
    // A write that fails during the run: exit 3 naming the file (what was written is whole).
    auto writeFailed = [&](int f, const std::exception& e) {
        progress.finish();
        if (!opt.video.empty()) {
            // The frames so far make a whole video, unless the encoder is what failed.
            video.stop();
            std::error_code ec;
            if (video.failed()) fs::remove(opt.video, ec);
        }
        std::fprintf(stderr, "sphsim: frame %d: %s\n", f, e.what());
        return kExitDiverged;
    };

    RunTotals totals;
    Snapshot snapshot;
    render::Image image;
    for (int f = 1; f <= frames; ++f) {
        const auto t0 = Clock::now();
        FrameStep step;
        try {
            step = stepFrame(*sim);
        } catch (const StepLimitError& e) {  // the run got too fast for its resolution
            progress.finish();
            std::fprintf(stderr, "sphsim: the simulation failed: %s\n", e.what());
            return kExitDiverged;
        } catch (const WriteError& e) {  // a probe row that could not be written
            return writeFailed(f, e);
        } catch (const std::exception& e) {  // a motion function failed at run time
            progress.finish();
            std::fprintf(stderr, "sphsim: frame %d: %s\n", f, e.what());
            return kExitBadInput;
        }
        FrameRecord& rec = step.record;
        if (const auto& why = step.divergence) {
            progress.finish();
            std::fprintf(stderr, "sphsim: the simulation failed at frame %d (t = %.4f s): %s\n", f, rec.stats.time,
                         why->c_str());
            rec.totalMs = msSince(t0);
            try {
                if (csv) csv->write(rec);
            } catch (const std::exception& e) {
                std::fprintf(stderr, "sphsim: %s\n", e.what());
            }
            return kExitDiverged;
        }
        // Only frames that are written (images, the video) are drawn.
        const bool png = opt.pngEvery > 0 && f % opt.pngEvery == 0;
        const bool screenshot = f == frames && !opt.screenshot.empty();
        if (render && (png || screenshot || video.active())) {
            image = renderFrame(*sim, *renderer, snapshot, rec);
            try {
                if (png) render::writePng(fs::path(opt.outDir) / fmt::format("frame_{:06d}.png", f), image.width, image.height, image.rgba);
                if (screenshot) render::writePng(opt.screenshot, image.width, image.height, image.rgba);
                if (video.active()) {
                    if (image.width != video.width() || image.height != video.height())
                        image = render::crop(image, video.width(), video.height());
                    video.add(f, image.rgba);
                }
            } catch (const std::exception& e) {
                return writeFailed(f, e);
            }
        }
        try {
            if (opt.exportEvery > 0 && f % opt.exportEvery == 0) {
                const auto path = fs::path(opt.outDir) / fmt::format("particles_{:06d}.{}", f, extension(*format));
                exportParticles(path.string(), *format, solver.particles(), solver.time());
            }
            rec.totalMs = msSince(t0);
            if (csv) csv->write(rec);
        } catch (const std::exception& e) {
            return writeFailed(f, e);
        }
        totals.add(rec, 1.0 / sim->fps());
        progress.update(f, rec.stats.time);
    }
    progress.finish();
    if (video.active()) {
        const int n = video.stop();
        if (video.failed()) {
            // An unplayable video is not left behind.
            std::error_code ec;
            fs::remove(opt.video, ec);
            std::fprintf(stderr, "sphsim: cannot write %s: the encoder (ffmpeg) failed%s%s\n", opt.video.c_str(),
                         video.encoderMessage().empty() ? "" : ": ", video.encoderMessage().c_str());
            return kExitDiverged;
        }
        std::fprintf(stderr, "sphsim: wrote %s (%d frames)\n", opt.video.c_str(), n);
    }
    if (frames > 0) printPaperTables(stdout, totals);
    if (sim->reloadStatus().reloads || sim->reloadStatus().failures)
        fmt::print("\nscene reloads applied: {}, rejected: {}\n", sim->reloadStatus().reloads, sim->reloadStatus().failures);
    return kExitOk;
}

}  // namespace sph::app
