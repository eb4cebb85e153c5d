// ImGui drawn through our renderer into the offscreen context.
#include <doctest/doctest.h>

#include <glad/gl.h>

#include <imgui.h>

#include "ImGuiRenderer.h"
#include "Legend.h"
#include "OffscreenContext.h"
#include "RenderTestUtil.h"

using namespace sph::render;
using rtest::pixel;

namespace {

constexpr int W = 200, H = 150;

// An ImGui context for one test, with no imgui.ini written.
struct ImGuiFixture {
    ImGuiContext* context = ImGui::CreateContext();
    ImGuiFixture() {
        ImGui::GetIO().IniFilename = nullptr;
        ImGui::GetIO().DisplaySize = ImVec2(W, H);
        ImGui::GetIO().DeltaTime = 1.0f / 60.0f;
    }
    ~ImGuiFixture() { ImGui::DestroyContext(context); }
};

int changedPixels(const std::vector<std::uint8_t>& img, int x0, int y0, int x1, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            const auto p = pixel(img, W, x, y);
            n += (p.r | p.g | p.b) != 0;
        }
    return n;
}

void clearBlack() {
    glViewport(0, 0, W, H);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
}

}  // namespace

TEST_CASE("ImGui windows are drawn where they are placed") {
    OffscreenContext ctx(W, H);
    ImGuiFixture gui;
    ImGuiRenderer renderer(rtest::shaderDir());

    ImGui::NewFrame();
    ImGui::SetNextWindowPos(ImVec2(10, 20));
    ImGui::SetNextWindowSize(ImVec2(120, 70));
    ImGui::Begin("Panel");
    ImGui::Text("particles: %d", 1234);
    ImGui::End();
    ImGui::Render();

    clearBlack();
    renderer.render(ImGui::GetDrawData());
    const auto img = ctx.readRgba();
    CHECK(changedPixels(img, 10, 20, 130, 90) > 120 * 70 / 2);  // the window's background
    CHECK(changedPixels(img, 140, 0, W, H) == 0);             // nothing beside it
    CHECK(changedPixels(img, 0, 100, W, H) == 0);             // nor below

    // Text: the window body holds pixels brighter than its background.
    int bright = 0;
    for (int y = 45; y < 85; ++y)
        for (int x = 12; x < 128; ++x) bright += pixel(img, W, x, y).r > 200;
    CHECK(bright > 10);
    CHECK(glGetError() == GL_NO_ERROR);
}

TEST_CASE("the legend is drawn at the right edge") {
    OffscreenContext ctx(W, H);
    ImGuiFixture gui;
    ImGuiRenderer renderer(rtest::shaderDir());

    for (auto colorBy : {sph::ColorBy::Speed, sph::ColorBy::Kind}) {
        CAPTURE(static_cast<int>(colorBy));
        ImGui::NewFrame();
        drawLegend(ImGui::GetForegroundDrawList(), W, H, {"speed (m/s)", 0.0f, 2.5f, colorBy, ""});
        ImGui::Render();
        clearBlack();
        renderer.render(ImGui::GetDrawData());
        const auto img = ctx.readRgba();
        CHECK(changedPixels(img, W / 2, 0, W, H / 2) > 100);
        CHECK(changedPixels(img, 0, 0, W / 4, H) == 0);
    }
}
