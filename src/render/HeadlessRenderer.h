// One call per frame for rendering without a window: upload a snapshot, draw it with the
// scene's camera and a colour legend, and read the image back, timing each part.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "ImGuiRenderer.h"
#include "OffscreenContext.h"
#include "ParticleRenderer.h"
#include "RenderOptions.h"
#include "Scene.h"
#include "Snapshot.h"

struct ImGuiContext;

namespace sph::render {

struct FrameTimings {
    double uploadSeconds = 0.0;    // Snapshot -> vertex buffers
    double drawSeconds = 0.0;      // particles, boxes and legend, until the GPU has finished
    double readbackSeconds = 0.0;  // framebuffer -> memory
};

struct Image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;  // rows top-down
};

class HeadlessRenderer {
public:
    // Makes context current and builds the renderers (throws ShaderError). The context must
    // outlive this object; images have the context's size, so create it with
    // RenderOptions::width x height.
    explicit HeadlessRenderer(OffscreenContext& context, std::filesystem::path shaderDir = defaultShaderDir());
    ~HeadlessRenderer();
    HeadlessRenderer(const HeadlessRenderer&) = delete;
    HeadlessRenderer& operator=(const HeadlessRenderer&) = delete;

    // Renders snapshot as options (camera, colouring, visibility) say. timings, when given,
    // receives the time of each stage.
    Image render(const Snapshot& snapshot, const RenderOptions& options, FrameTimings* timings = nullptr);

    void setLegendVisible(bool on) { legend_ = on; }
    ParticleRenderer& particles() { return *particles_; }

private:
    void drawLegend(const Snapshot& snapshot, const RenderOptions& options);

    OffscreenContext& context_;
    std::unique_ptr<ParticleRenderer> particles_;
    ImGuiContext* imgui_ = nullptr;  // private to this renderer, separate from any GUI's
    std::unique_ptr<ImGuiRenderer> imguiRenderer_;
    bool legend_ = true;
};

}  // namespace sph::render
