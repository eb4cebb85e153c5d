#include "OffscreenContext.h"

#include "GlLoader.h"  // glad first: it must precede any GL/gl.h

#include <GL/osmesa.h>

#include "Readback.h"

#include <stdexcept>

namespace sph::render {

namespace {

GLADapiproc osmesaLoad(const char* name) {
    return reinterpret_cast<GLADapiproc>(OSMesaGetProcAddress(name));
}

void checkSize(int width, int height) {
    if (width <= 0 || height <= 0)
        throw std::runtime_error("offscreen context: invalid size " + std::to_string(width) +
                                 "x" + std::to_string(height));
}

}  // namespace

OffscreenContext::OffscreenContext(int width, int height) {
    checkSize(width, height);
    // Without explicit attributes OSMesa gives a legacy compatibility context; the renderer
    // is written against the 3.3 core profile, which the window also uses, so ask for it.
    const int attribs[] = {
        OSMESA_FORMAT, OSMESA_RGBA,
        OSMESA_DEPTH_BITS, 24,
        OSMESA_STENCIL_BITS, 0,
        OSMESA_ACCUM_BITS, 0,
        OSMESA_PROFILE, OSMESA_CORE_PROFILE,
        OSMESA_CONTEXT_MAJOR_VERSION, 3,
        OSMESA_CONTEXT_MINOR_VERSION, 3,
        0,
    };
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!context_)
        throw std::runtime_error(
            "OSMesa could not create an OpenGL 3.3 core profile context "
            "(is Mesa's gallium OSMesa with llvmpipe installed?)");
    width_ = width;
    height_ = height;
    buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
    try {
        makeCurrent();
    } catch (...) {
        OSMesaDestroyContext(context_);
        throw;
    }
}

OffscreenContext::~OffscreenContext() {
    if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context_);
}

void OffscreenContext::makeCurrent() {
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
        throw std::runtime_error("OSMesaMakeCurrent failed for a " + std::to_string(width_) + "x" +
                                 std::to_string(height_) + " buffer");
    detail::ensureGlLoaded(detail::GlLoader::OSMesa, osmesaLoad);
}

void OffscreenContext::resize(int width, int height) {
    checkSize(width, height);
    width_ = width;
    height_ = height;
    buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
    makeCurrent();
}

std::vector<std::uint8_t> OffscreenContext::readRgba() const {
    // OSMesa's buffer has the alpha the drawing left; images of it keep that.
    return render::readRgba({0, 0, width_, height_}, false);
}

std::string OffscreenContext::description() const {
    auto str = [](GLenum name) {
        const auto* s = reinterpret_cast<const char*>(glGetString(name));
        return std::string(s ? s : "?");
    };
    return str(GL_RENDERER) + ", OpenGL " + str(GL_VERSION);
}

}  // namespace sph::render
