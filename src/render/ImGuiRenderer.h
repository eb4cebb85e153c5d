// Draws ImGui's output (ImDrawData) with the project's own GL 3.3 code, loaded through glad.
// It works in a window and in the offscreen context alike, which is how headless images get
// their text. Destroy it while its GL context is current, before the context.
#pragma once

#include <filesystem>
#include <memory>

#include "ShaderProgram.h"

struct ImDrawData;

namespace sph::render {

class ImGuiRenderer {
public:
    // Builds the current ImGui context's font atlas into a texture and loads imgui.vert/.frag
    // from shaderDir. Needs a current GL context and ImGui context. Throws ShaderError.
    explicit ImGuiRenderer(std::filesystem::path shaderDir = defaultShaderDir());
    ~ImGuiRenderer();
    ImGuiRenderer(const ImGuiRenderer&) = delete;
    ImGuiRenderer& operator=(const ImGuiRenderer&) = delete;

    // Draws over whatever is in the framebuffer: alpha blending, scissor per command, no depth.
    // The GL state it changes is restored afterwards.
    void render(const ImDrawData* drawData);

    bool reloadShaders() { return shader_->reloadIfChanged(); }
    const ShaderProgram& shader() const { return *shader_; }

private:
    std::unique_ptr<ShaderProgram> shader_;
    unsigned int vao_ = 0, vbo_ = 0, ibo_ = 0, fontTexture_ = 0;
};

}  // namespace sph::render
