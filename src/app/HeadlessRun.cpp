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

#include "Checkpoint.h"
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

// A PNG written whole or not at all: to a temporary name beside it, then renamed.
void writePngAtomic(const fs::path& path, const render::Image& image) {
    const fs::path tmp = partialFileFor(path);
    try {
        render::writePng(tmp, image.width, image.height, image.rgba);
    } catch (const std::exception& e) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw WriteError("cannot write " + path.string() + " (" + e.what() + ")");
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw WriteError("cannot write " + path.string() + ": " + ec.message());
    }
}

int badOutput(const std::string& option, const std::string& value, const std::string& why) {
    std::fprintf(stderr, "sphsim: %s %s: %s\n", option.c_str(), value.c_str(), why.c_str());
    return kExitBadInput;
}

// The checkpoint is renamed over its path: only a regular file may be there, and no other output.
std::optional<std::string> checkpointPathProblem(const fs::path& path, const RunOptions& opt) {
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (fs::exists(status) && !fs::is_regular_file(status)) return std::string("it is not a regular file");
    const std::pair<const char*, const std::string*> others[] = {
        {"--stats", &opt.statsFile}, {"--probes", &opt.probesFile}, {"--screenshot", &opt.screenshot}, {"--video", &opt.video}};
    for (const auto& [option, other] : others) {
        if (other->empty()) continue;
        const bool same = fs::exists(*other, ec) ? fs::equivalent(path, *other, ec)
                                                 : fs::weakly_canonical(path, ec) == fs::weakly_canonical(*other, ec);
        if (same) return std::string("it is also the ") + option + " file";
    }
    return std::nullopt;
}

// Puts a checkpoint's state into the freshly loaded sim, once its scene is found to be the
// checkpoint's (or --resume-anyway); 0, or the exit code after a message.
int resumeRun(CheckpointData& c, Simulation& sim, const SceneIdentity& now, const RunOptions& opt) {
    const std::vector<std::string> changes = sceneChanges(c.scene, now);
    if (!changes.empty()) {
        std::fprintf(stderr, "sphsim: --resume %s: %s since the checkpoint:\n", opt.resume.c_str(),
                     opt.resumeAnyway ? "resuming anyway, although the scene has changed" : "the scene has changed");
        for (const std::string& line : changes) std::fprintf(stderr, "  %s\n", line.c_str());
        if (!opt.resumeAnyway) {
            std::fprintf(stderr, "  (run the scene as it was, or add --resume-anyway to continue with it as it is)\n");
            return kExitBadInput;
        }
    }
    if (c.scene.threads != now.threads)
        std::fprintf(stderr, "sphsim: --resume: the checkpoint's run used %d solver threads, this one %d: the result may "
                             "differ from the uninterrupted run's in the last digits\n", c.scene.threads, now.threads);
    if (c.progress.stats && opt.statsFile.empty())
        std::fprintf(stderr, "sphsim: --resume: the checkpoint's run wrote a stats file; without --stats it is not continued\n");
    if (c.run.probeFiles > 0 && opt.probesFile.empty())
        std::fprintf(stderr, "sphsim: --resume: the checkpoint's run wrote a probe file; without --probes it is not continued\n");
    try {
        const double time = c.solver.time;
        const int frame = c.run.frame;
        restoreCheckpoint(c, sim, opt.resume, opt.probesFile);
        std::fprintf(stderr, "sphsim: resuming %s at frame %d (t = %.4f s)\n", opt.resume.c_str(), frame, time);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sphsim: --resume: %s\n", e.what());
        return kExitBadInput;
    }
    return 0;
}

}  // namespace

int runHeadless(const RunOptions& opt) {
    const bool render = !opt.noRender;
    if (!render && !opt.screenshot.empty())
        std::fprintf(stderr, "sphsim: --screenshot is ignored with --no-render (nothing is drawn)\n");
    if (!render && opt.pngEvery > 0)
        std::fprintf(stderr, "sphsim: --png-every is ignored with --no-render (nothing is drawn)\n");
    // --resume: the checkpoint is checked before the scene loads, and the probe file is
    // continued from it rather than started again.
    std::optional<CheckpointData> resume;
    if (!opt.resume.empty()) {
        try {
            resume = readCheckpoint(opt.resume);
        } catch (const CheckpointError& e) {
            std::fprintf(stderr, "sphsim: --resume: %s\n", e.what());
            return kExitBadInput;
        }
    }
    std::unique_ptr<Simulation> sim =
        Simulation::open(opt.scene, opt.sets, opt.watch, resume ? std::string() : opt.probesFile);
    if (!sim) return kExitBadInput;
    SceneIdentity identity = identify(*sim, opt.sets);
    const int frames = opt.frames >= 0 ? opt.frames : sim->scene().output.frames;
    const auto format = parseExportFormat(opt.exportFormat);

    // Every output path is checked before the run: exit 2 naming it.
    const std::vector<std::string>& sceneFiles = sim->sceneFiles();
    const bool images = render && opt.pngEvery > 0, exports = opt.exportEvery > 0;
    if (images || exports) {
        if (auto why = writableFolder(opt.outDir)) return badOutput("--out", opt.outDir, *why);
        static const std::regex ours(R"((frame_\d{6}\.png)|(particles_\d{6}\.(csv|vtk|ply)))");
        for (const std::string& f : sceneFiles) {
            std::error_code ec;
            const fs::path p(f);
            if (fs::equivalent(p.parent_path().empty() ? "." : p.parent_path(), opt.outDir, ec) &&
                std::regex_match(p.filename().string(), ours))
                return badOutput("--out", opt.outDir, "the run would overwrite the scene's file " + f);
        }
    }
    if (!opt.statsFile.empty())
        if (auto why = outputFileProblem(opt.statsFile, sceneFiles)) return badOutput("--stats", opt.statsFile, *why);
    if (render && !opt.screenshot.empty())
        if (auto why = outputFileProblem(opt.screenshot, sceneFiles))
            return badOutput("--screenshot", opt.screenshot, *why);
    if (!opt.video.empty())
        if (auto why = outputFileProblem(opt.video, sceneFiles)) return badOutput("--video", opt.video, *why);
    std::error_code exists;
    if (resume && !opt.video.empty() && fs::exists(opt.video, exists))
        return badOutput("--video", opt.video,
                         "a video cannot be continued, and this one may hold the interrupted run's frames: name another file");
    const std::string checkpointPath = opt.checkpointFile.empty() ? defaultCheckpointPath(opt.outDir) : opt.checkpointFile;
    if (opt.checkpointEvery > 0) {
        if (auto why = outputFileProblem(checkpointPath, sceneFiles)) return badOutput("--checkpoint", checkpointPath, *why);
        if (auto why = checkpointPathProblem(checkpointPath, opt)) return badOutput("--checkpoint", checkpointPath, *why);
    } else if (!opt.checkpointFile.empty()) {
        std::fprintf(stderr, "sphsim: --checkpoint is ignored without --checkpoint-every (nothing is saved)\n");
    }

    // Once every output has passed its checks: resuming cuts the probe file back to the checkpoint.
    if (resume)
        if (const int code = resumeRun(*resume, *sim, identity, opt)) return code;

    std::unique_ptr<StatsCsv> csv;
    std::unique_ptr<render::OffscreenContext> context;
    std::unique_ptr<render::HeadlessRenderer> renderer;
    Recorder video;
    try {
        if (!opt.video.empty() && !render) throw std::runtime_error("--video needs rendering: drop --no-render");
        if (!opt.statsFile.empty()) {
            std::vector<std::string> names;  // a force and torque column group per obstacle
            for (const ObstacleDesc& o : sim->solver().obstacles()) names.push_back(o.name);
            const bool continued = resume && resume->progress.stats;  // after the checkpoint's rows
            csv = std::make_unique<StatsCsv>(opt.statsFile, names, continued ? resume->progress.statsBytes : -1);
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
    Progress progress(frames, sim->fps(), opt.progress, sim->frame());
    if (resume && sim->frame() >= frames)
        std::fprintf(stderr, "sphsim: the checkpoint is at frame %d, the run has %d: nothing is left to run\n", sim->frame(),
                     frames);
    fmt::print(stderr, "sphsim: {} - {} fluid + {} obstacle particles, h = {:g}, spacing = {:.4g}, {} frames at {:g} fps, grid {}\n",
               sim->scene().name, solver.fluidCount(), solver.obstacleCount(), solver.params().smoothingRadius,
               solver.particleSpacing(), frames, sim->fps(), findParam("grid")->format(solver.params()));
    fmt::print(stderr, "sphsim: plan: neighbours per particle about {:.0f}, solver steps per frame about {:.0f} at the start\n",
               sim->plan().neighborsPerParticle, sim->plan().stepsPerFrame);
    fmt::print(stderr, "sphsim: plan: {}\n", sim->plan().model);
    // A write that fails during the run: exit 3 naming the file (what was written is whole).
    auto writeFailed = [&](int f, const std::exception& e) {
        progress.finish();
        std::fprintf(stderr, "sphsim: frame %d: %s\n", f, e.what());
        return kExitDiverged;
    };

    RunTotals totals = resume ? resume->progress.totals : RunTotals{};
    int identityReloads = sim->reloadStatus().reloads;
    Snapshot snapshot;
    render::Image image;
    for (int f = sim->frame() + 1; f <= frames; ++f) {
        const auto t0 = Clock::now();
        FrameStep step;
        try {
            step = stepFrame(*sim);
        } catch (const StepLimitError& e) {  // the run got too fast for its resolution
            progress.finish();
            std::fprintf(stderr, "sphsim: the simulation failed: %s\n", e.what());
            return kExitDiverged;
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
                if (png) writePngAtomic(fs::path(opt.outDir) / fmt::format("frame_{:06d}.png", f), image);
                if (screenshot) writePngAtomic(opt.screenshot, image);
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
        if (opt.checkpointEvery > 0 && f % opt.checkpointEvery == 0) {
            if (sim->reloadStatus().reloads != identityReloads) {  // the scene the run goes on with
                identity = identify(*sim, opt.sets);
                identityReloads = sim->reloadStatus().reloads;
            }
            try {
                writeCheckpoint(checkpointPath, *sim, identity, {csv != nullptr, csv ? csv->bytes() : 0, totals});
            } catch (const std::exception& e) {
                return writeFailed(f, e);
            }
        }
        progress.update(f, rec.stats.time);
    }
    progress.finish();
    if (video.active()) {
        const int n = video.stop();
        if (video.failed()) {
            std::fprintf(stderr, "sphsim: ffmpeg failed writing %s\n", opt.video.c_str());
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
