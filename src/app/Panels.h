// The window's Dear ImGui panels: Parameters (run controls, every solver parameter from
// sph::paramTable(), the scene's own parameters, render options), Timings (the paper's five
// per-frame timings and their recent history), Diagnostics, Script (hot reload status and
// errors) and the help overlay.
//
// Panels only read published frames and send commands; they never touch the Simulation.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "SimulationThread.h"
#include "SurfaceRenderer.h"

namespace sph::app {

// The paper's five timings of one output frame, in milliseconds.
struct FrameTimingRow {
    float total = 0;           // the frame's serial cost: solver + snapshot copy + upload + draw
    float neighbor = 0;        // neighbour search (FrameStats)
    float simulate = 0;        // simulation update (FrameStats)
    float graphicsUpdate = 0;  // snapshot copy + ParticleRenderer::upload
    float draw = 0;            // ParticleRenderer::draw and the legend, to glFinish
};

// The last kSize rows, as ring buffers PlotLines can draw directly.
class TimingHistory {
public:
    static constexpr int kSize = 240;
    static constexpr int kSeries = 5;
    void add(const FrameTimingRow& row);
    int count() const { return count_; }
    int offset() const { return count_ < kSize ? 0 : next_; }  // index of the oldest row
    const float* series(int s) const { return data_[s].data(); }
    FrameTimingRow latest() const { return latest_; }
    float mean(int s) const;
    float max(int s) const;

private:
    std::array<std::array<float, kSize>, kSeries> data_{};
    int next_ = 0, count_ = 0;
    FrameTimingRow latest_;
};

// What the render thread knows that the panels show.
struct UiInfo {
    double displayFps = 0.0;
    std::string shaderErrors;  // "" when the shaders are fine
    bool recording = false;
    std::string recordTarget;  // folder or video file
    int recordedFrames = 0;
    std::string message;       // e.g. where the last screenshot went
    bool watching = true;      // hot reload on
    render::SurfacePassTimes surfacePasses;  // the last draw's surface passes, ms (zero in points mode)
};

struct PanelActions {
    bool screenshot = false;
    bool toggleRecording = false;
    bool resetCamera = false;
    bool quit = false;
};

class Panels {
public:
    explicit Panels(SimulationThread& sim) : sim_(sim) {}

    // Builds this frame's panels (between ImGui::NewFrame and ImGui::Render).
    PanelActions draw(const SimFrame& frame, const TimingHistory& timings, const UiInfo& ui);

    bool visible = true;    // all panels (G)
    bool showHelp = false;  // the key bindings (H, F1)

private:
    void drawRunControls(const SimStatus& s, const UiInfo& ui, PanelActions& actions);
    void drawParameters(const SimFrame& frame);
    void drawSceneParams(const SimStatus& s);
    void drawRenderOptions(const SimFrame& frame);
    void drawTimings(const SimFrame& frame, const TimingHistory& timings, const UiInfo& ui);
    void drawDiagnostics(const SimFrame& frame);
    void drawScript(const SimStatus& s, const UiInfo& ui);
    void drawHelp();

    // An edit is shown as the user left it until the simulation has run its command; then the
    // published value takes over (which is the old one if the command was rejected).
    double shown(const std::string& key, double published, std::uint64_t applied);
    void pending(const std::string& key, double value, std::uint64_t ticket) { pending_[key] = {value, ticket}; }

    SimulationThread& sim_;
    std::map<std::string, std::pair<double, std::uint64_t>> pending_;
    std::map<std::string, double> sceneEdits_;  // scene parameters, applied on reset
    bool lastProblem_ = false;
};

}  // namespace sph::app
