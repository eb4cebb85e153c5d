// A running scene: the solver, the Lua scene it came from, and hot reload.
//
// Owned by the simulation thread (in a window) or the main thread (headless); nothing else
// touches it. Reloads and parameter edits are applied only between steps.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "FileWatcher.h"
#include "SceneLoader.h"
#include "Snapshot.h"
#include "Solver.h"

namespace sph::app {

struct ReloadStatus {
    int reloads = 0;               // reloads applied so far
    int failures = 0;              // broken edits rejected
    std::string lastError;         // "file:line: message" of the last rejected edit, "" if none
    double lastReloadTime = -1.0;  // simulated time when the last reload took effect
    std::chrono::system_clock::time_point lastReloadWall{};
};

class Simulation {
public:
    // Loads the scene and builds the solver; throws script::ScriptError or SceneError.
    Simulation(std::string scenePath, script::Overrides overrides);
    ~Simulation();

    // Watches the scene file and its includes; a save is applied at the next step boundary.
    void enableHotReload();

    // Advances to the next output frame (1/fps later). Pending reloads are applied between
    // the steps. Returns the frame's statistics; check divergence() afterwards.
    FrameStats advanceFrame();
    std::optional<std::string> divergence(const FrameStats& f) const { return solver_->divergence(f.last); }

    // Applies a reload now if the watcher saw a change (true if it tried).
    bool pollReload();
    // Reloads the script and rebuilds all particles from it (the "reset" of the window).
    void reset();
    // Applies new solver parameters (validated; throws SceneError, changing nothing).
    void setParams(const SolverParams& p) { solver_->setParams(p); }

    void fillSnapshot(Snapshot& out) const;

    const Solver& solver() const { return *solver_; }
    Solver& solver() { return *solver_; }
    const SceneDesc& scene() const { return scene_.desc; }
    RenderOptions& renderOptions() { return render_; }
    const RenderOptions& renderOptions() const { return render_; }
    int frame() const { return frame_; }
    double fps() const { return scene_.desc.output.fps; }
    const ReloadStatus& reloadStatus() const { return reload_; }
    const std::string& scenePath() const { return path_; }

private:
    bool applyReload();

    std::string path_;
    script::Overrides overrides_;
    script::LoadedScene scene_;
    std::unique_ptr<Solver> solver_;
    std::unique_ptr<script::FileWatcher> watcher_;
    RenderOptions render_;
    ReloadStatus reload_;
    int frame_ = 0;
};

// The bounding box of the axis-aligned planes (for drawing); unbounded axes take fallback's.
void planeBounds(const std::vector<Plane>& planes, glm::vec3& lo, glm::vec3& hi, const glm::vec3& fallbackLo,
                 const glm::vec3& fallbackHi);

}  // namespace sph::app
