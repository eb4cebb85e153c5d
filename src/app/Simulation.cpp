#include "Simulation.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "Vorticity.h"

namespace sph::app {

Simulation::Simulation(std::string scenePath, script::Overrides overrides)
    : path_(std::move(scenePath)), overrides_(std::move(overrides)) {
    scene_ = script::loadScene(path_, overrides_);
    solver_ = std::make_unique<Solver>(scene_.desc);
    render_ = scene_.render;
    fps_ = scene_.desc.output.fps;
    probes_ = makeProbes(scene_.desc);
}

Simulation::~Simulation() = default;

// Samples kept in memory for the window's plots.
constexpr std::size_t kProbeHistory = 20000;

std::unique_ptr<ProbeRecorder> Simulation::makeProbes(const SceneDesc& desc) {
    if (desc.probes.empty()) return nullptr;
    auto r = std::make_unique<ProbeRecorder>(desc.probes, desc.probeRate, kProbeHistory);
    if (!probePath_.empty()) {
        const std::string path = probeFiles_ == 0 ? probePath_ : probeFileWithSuffix(probePath_, probeFiles_);
        r->openFile(path);
        ++probeFiles_;
        if (probeFiles_ > 1) std::fprintf(stderr, "sphsim: a new probe set: its samples go to %s\n", path.c_str());
    }
    return r;
}

void Simulation::setProbeFile(const std::string& path) {
    probePath_ = path;
    probeFiles_ = 0;
    if (scene_.desc.probes.empty()) {
        std::fprintf(stderr, "sphsim: the scene declares no probes; %s is written once it does\n", path.c_str());
        probes_.reset();
        return;
    }
    probes_ = makeProbes(scene_.desc);
}

void Simulation::fillProbeView(ProbeView& out, std::size_t maxSamples) const {
    if (!probes_) {
        out = ProbeView{};
        return;
    }
    out.probes = probes_->probes();
    out.columns = probes_->columns();
    out.samples = probes_->samples();
    out.file = probes_->filePath();
    const auto& t = probes_->times();
    const std::size_t first = t.size() > maxSamples ? t.size() - maxSamples : 0;
    out.times.assign(t.begin() + static_cast<std::ptrdiff_t>(first), t.end());
    out.values.resize(out.columns.size());
    for (std::size_t c = 0; c < out.columns.size(); ++c) {
        const auto& v = probes_->values(c);
        out.values[c].assign(v.begin() + static_cast<std::ptrdiff_t>(first), v.end());
    }
}

std::unique_ptr<Simulation> Simulation::open(const std::string& scenePath, const script::Overrides& overrides,
                                             bool watch, const std::string& probeFile) {
    std::unique_ptr<Simulation> sim;
    try {
        sim = std::make_unique<Simulation>(scenePath, overrides);
        if (!probeFile.empty()) sim->setProbeFile(probeFile);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sphsim: %s\n", e.what());
        return nullptr;
    }
    if (watch) sim->enableHotReload();
    return sim;
}

void Simulation::enableHotReload() {
    if (!watcher_) watcher_ = std::make_unique<script::FileWatcher>();
    watcher_->start(scene_.files);
}

bool Simulation::pollReload() {
    if (!watcher_ || !watcher_->takeChange()) return false;
    applyReload();
    return true;
}

bool Simulation::applyReload() {
    // A reload builds a complete new scene from the file; only if every part of it is valid is
    // it swapped in. A broken edit leaves the running simulation exactly as it was.
    try {
        script::LoadedScene next = script::loadScene(path_, overrides_);
        if (next.desc.obstacles.size() != solver_->obstacles().size())
            throw SceneError("the edit changes the number of obstacles (" + std::to_string(solver_->obstacles().size()) +
                             " -> " + std::to_string(next.desc.obstacles.size()) + "): reset to rebuild the scene");
        // The same probe columns keep their file; a changed set starts the next one.
        solver_->setParams(next.desc.params);  // validates first, throws before changing anything
        solver_->setObstacleMotions(next.desc.obstacles);
        solver_->setPlanes(next.desc.planes);
        // The same probe columns keep their file; a changed set starts the next one.
        if (probes_ && sameProbeColumns(probes_->probes(), next.desc.probes)) {
            probes_->update(next.desc.probes, next.desc.probeRate);
        } else {
            try {
                probes_ = makeProbes(next.desc);
            } catch (const std::exception& e) {
                probes_.reset();
                std::fprintf(stderr, "sphsim: %s: the probes are not recorded\n", e.what());
            }
        }
        render_ = next.render;
        if (watcher_) watcher_->setFiles(next.files);
        scene_ = std::move(next);
        ++reload_.reloads;
        reload_.lastError.clear();
        reload_.errorFile.clear();
        reload_.errorLine = 0;
        reload_.lastReloadTime = solver_->time();
        reload_.lastReloadWall = std::chrono::system_clock::now();
        std::fprintf(stderr, "sphsim: reloaded %s at t = %.4f s (reload %d)\n", path_.c_str(), solver_->time(),
                     reload_.reloads);
        return true;
    } catch (const script::ScriptError& e) {
        recordError(e.what(), e.file(), e.line());
        if (watcher_ && !e.files().empty()) watcher_->setFiles(e.files());
    } catch (const std::exception& e) {
        recordError(path_ + ": " + e.what(), path_, 0);
    }
    ++reload_.failures;
    std::fprintf(stderr, "sphsim: reload rejected, still running the last good scene: %s\n", reload_.lastError.c_str());
    return false;
}

void Simulation::recordError(const std::string& message, const std::string& file, int line) {
    reload_.lastError = message;
    reload_.errorFile = file;
    reload_.errorLine = line;
}

void Simulation::reset(const script::Overrides& sceneParams) {
    // The reset reads the file as it is now, so a save seen by the watcher before this point
    // needs no reload of its own afterwards.
    if (watcher_) watcher_->takeChange();
    script::Overrides overrides = overrides_;
    for (const auto& [name, value] : sceneParams) {
        std::erase_if(overrides, [&](const auto& o) { return o.first == name; });
        overrides.emplace_back(name, value);
    }
    script::LoadedScene next;
    std::unique_ptr<Solver> solver;
    try {
        next = script::loadScene(path_, overrides);
        solver = std::make_unique<Solver>(next.desc);
    } catch (const script::ScriptError& e) {
        recordError(e.what(), e.file(), e.line());
        if (watcher_ && !e.files().empty()) watcher_->setFiles(e.files());
        throw;
    } catch (const std::exception& e) {
        recordError(path_ + ": " + e.what(), path_, 0);
        throw;
    }
    std::unique_ptr<ProbeRecorder> probes;
    try {
        probes = makeProbes(next.desc);
    } catch (const std::exception& e) {
        recordError(path_ + ": " + e.what(), path_, 0);
        throw;
    }
    solver_ = std::move(solver);
    probes_ = std::move(probes);
    render_ = next.render;
    fps_ = next.desc.output.fps;
    if (watcher_) watcher_->setFiles(next.files);
    scene_ = std::move(next);
    overrides_ = std::move(overrides);
    frame_ = 0;
    ++resets_;
    autoRange_.restart();
    reload_.lastError.clear();
    reload_.errorFile.clear();
    reload_.errorLine = 0;
}

FrameStats Simulation::advanceFrame(const std::function<void()>& betweenSteps) {
    const double frameEnd = (frame_ + 1) / fps_;
    // Probes sample at step ends: before each step (the end of the previous one) and at the end
    // of the frame; a time already sampled is not sampled again.
    FrameStats f = solver_->advanceTo(frameEnd, [&] {
        sampleProbes();
        pollReload();
        if (betweenSteps) betweenSteps();
    });
    sampleProbes();
    f.frame = ++frame_;
    return f;
}

void planeBounds(const std::vector<Plane>& planes, glm::vec3& lo, glm::vec3& hi, const glm::vec3& fallbackLo,
                 const glm::vec3& fallbackHi) {
    const float inf = std::numeric_limits<float>::infinity();
    lo = glm::vec3(-inf);
    hi = glm::vec3(inf);
    for (const Plane& p : planes)
        for (int a = 0; a < 3; ++a) {
            if (std::abs(std::abs(p.normal[a]) - 1.0f) > 1e-6f) continue;
            if (p.normal[a] > 0) lo[a] = std::max(lo[a], p.offset);
            else hi[a] = std::min(hi[a], -p.offset);
        }
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(lo[a])) lo[a] = fallbackLo[a];
        if (!std::isfinite(hi[a])) hi[a] = fallbackHi[a];
    }
}

void Simulation::fillSnapshot(Snapshot& s) const {
    const ParticleSet& p = solver_->particles();
    const std::size_t n = p.size();
    s.position.assign(p.position.begin(), p.position.end());
    s.kind.assign(p.kind.begin(), p.kind.end());
    s.scalar.resize(n);
    switch (render_.colorBy) {
    case ColorBy::Speed:
        for (std::size_t i = 0; i < n; ++i) s.scalar[i] = glm::length(p.velocity[i]);
        break;
    case ColorBy::Density:
        for (std::size_t i = 0; i < n; ++i) s.scalar[i] = p.density[i];
        break;
    case ColorBy::Pressure:
        for (std::size_t i = 0; i < n; ++i) s.scalar[i] = p.pressure[i];
        break;
    case ColorBy::Vorticity:
        vorticityMagnitude(p, static_cast<float>(solver_->params().smoothingRadius), s.scalar);
        break;
    case ColorBy::Kind:
        for (std::size_t i = 0; i < n; ++i) s.scalar[i] = p.kind[i];
        break;
    }
    s.scalarName = colorMode(render_.colorBy).title;
    ColorRange range = render_.range();
    s.scalarAutomatic = false;
    if (render_.colorBy == ColorBy::Kind) {
        range = {0.0f, 1.0f};
    } else if (range.automatic()) {
        fluidValues_.clear();
        for (std::size_t i = 0; i < n; ++i)
            if (p.isFluid(i)) fluidValues_.push_back(s.scalar[i]);
        range = autoRange_.update(render_.colorBy, fluidValues_);
        s.scalarAutomatic = true;
    }
    s.scalarMin = range.min;
    s.scalarMax = range.max;
    s.pointRadius = render_.pointRadius > 0 ? render_.pointRadius : 0.5f * static_cast<float>(solver_->particleSpacing());

    glm::vec3 plo(std::numeric_limits<float>::max()), phi(-std::numeric_limits<float>::max());
    for (std::size_t i = 0; i < n; ++i)
        if (p.isFluid(i)) { plo = glm::min(plo, p.position[i]); phi = glm::max(phi, p.position[i]); }
    s.planes = solver_->planes();
    planeBounds(s.planes, s.domainMin, s.domainMax, plo, phi);
    s.obstacles.clear();
    for (std::size_t o = 0; o < solver_->obstacles().size(); ++o)
        s.obstacles.push_back({solver_->obstaclePose(o).position, solver_->obstacles()[o].halfExtents});
    s.fluidCount = solver_->fluidCount();
    s.obstacleCount = solver_->obstacleCount();
    s.serial = ++serial_;
}

}  // namespace sph::app
