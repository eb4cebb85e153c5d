#include "HeadlessRenderer.h"

#include <glad/gl.h>

#include <chrono>

#include <imgui.h>

#include "Camera.h"
#include "Legend.h"

namespace sph::render {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// Makes an ImGui context current for a scope and puts the previous one back, so a GUI the
// application runs at the same time keeps its own state.
class ImGuiScope {
public:
    explicit ImGuiScope(ImGuiContext* context) : previous_(ImGui::GetCurrentContext()) {
        ImGui::SetCurrentContext(context);
    }
    ~ImGuiScope() { ImGui::SetCurrentContext(previous_); }
    ImGuiScope(const ImGuiScope&) = delete;
    ImGuiScope& operator=(const ImGuiScope&) = delete;

private:
    ImGuiContext* previous_;
};

}  // namespace

HeadlessRenderer::HeadlessRenderer(OffscreenContext& context, std::filesystem::path shaderDir) : context_(context) {
    context_.makeCurrent();
    particles_ = std::make_unique<ParticleRenderer>(shaderDir);
    imgui_ = ImGui::CreateContext();
    try {
        const ImGuiScope scope(imgui_);
        ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini next to the output
        ImGui::GetIO().LogFilename = nullptr;
        imguiRenderer_ = std::make_unique<ImGuiRenderer>(shaderDir);
    } catch (...) {
        ImGui::DestroyContext(imgui_);
        throw;
    }
}

HeadlessRenderer::~HeadlessRenderer() {
    // GL objects are deleted in whichever context is current; make sure it is ours.
    try {
        context_.makeCurrent();
    } catch (...) {
        // A destructor must not throw; the GL objects then go with the context.
    }
    {
        const ImGuiScope scope(imgui_);
        imguiRenderer_.reset();
    }
    ImGui::DestroyContext(imgui_);
}

void HeadlessRenderer::drawLegend(const Snapshot& snapshot, const RenderOptions& options) {
    const ImGuiScope scope(imgui_);
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(static_cast<float>(context_.width()), static_cast<float>(context_.height()));
    io.DeltaTime = 1.0f / 60.0f;
    ImGui::NewFrame();
    const LegendInfo info = legendFor(snapshot, options);
    render::drawLegend(ImGui::GetForegroundDrawList(), io.DisplaySize.x, io.DisplaySize.y, info);
    ImGui::Render();
    imguiRenderer_->render(ImGui::GetDrawData());
}

Image HeadlessRenderer::render(const Snapshot& snapshot, const RenderOptions& options, FrameTimings* timings) {
    context_.makeCurrent();
    FrameTimings t;

    auto start = Clock::now();
    particles_->upload(snapshot);
    t.uploadSeconds = secondsSince(start);

    start = Clock::now();
    particles_->draw(Camera(options.camera), options, context_.width(), context_.height());
    if (legend_) drawLegend(snapshot, options);
    glFinish();  // GL runs asynchronously: without this the time would be the time to queue
    t.drawSeconds = secondsSince(start);

    start = Clock::now();
    Image image{context_.width(), context_.height(), context_.readRgba()};
    t.readbackSeconds = secondsSince(start);

    if (timings) *timings = t;
    return image;
}

}  // namespace sph::render
