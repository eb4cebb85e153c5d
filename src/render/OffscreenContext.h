// An OpenGL 3.3 core context without a window or display, for headless rendering and tests.
//
// OSMesa (Mesa's llvmpipe) renders into a buffer owned by this object; that buffer is the
// context's default framebuffer, so the renderer draws to framebuffer 0 exactly as it does in
// a window and readRgba() reads it back with glReadPixels. Only one thread may use the
// context, and all GL calls go through glad (loaded by makeCurrent).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

struct osmesa_context;  // OSMesaContext, kept out of this header so GL/gl.h does not clash with glad

namespace sph::render {

class OffscreenContext {
public:
    // Creates the context and makes it current. Throws std::runtime_error when OSMesa cannot
    // create a 3.3 core context or the size is not positive.
    OffscreenContext(int width, int height);
    ~OffscreenContext();
    OffscreenContext(const OffscreenContext&) = delete;
    OffscreenContext& operator=(const OffscreenContext&) = delete;

    int width() const { return width_; }
    int height() const { return height_; }

    // Binds the context and its buffer to this thread and (re)loads glad when needed.
    void makeCurrent();

    // Reallocates the colour buffer; the context stays current. GL objects survive.
    void resize(int width, int height);

    // The default framebuffer as RGBA8, rows top-down (row 0 is the top of the image), which
    // is what image files expect. Waits for rendering to finish. The context must be current.
    std::vector<std::uint8_t> readRgba() const;

    // "renderer, version" of the driver, for logs.
    std::string description() const;

private:
    osmesa_context* context_ = nullptr;
    std::vector<std::uint8_t> buffer_;  // OSMesa's colour buffer, bottom-up rows
    int width_ = 0, height_ = 0;
};

}  // namespace sph::render
