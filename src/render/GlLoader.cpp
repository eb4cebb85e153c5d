#include "GlLoader.h"

#include <stdexcept>
#include <string>

namespace sph::render::detail {

namespace {
GlLoader g_loaded = GlLoader::None;
}

void ensureGlLoaded(GlLoader which, GLADloadfunc load) {
    if (g_loaded == which) return;
    const int version = gladLoadGL(load);
    if (version == 0) {
        g_loaded = GlLoader::None;
        throw std::runtime_error("could not load the OpenGL functions (gladLoadGL failed)");
    }
    if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 33) {
        g_loaded = GlLoader::None;
        throw std::runtime_error("OpenGL 3.3 is required, the context offers " +
                                 std::to_string(GLAD_VERSION_MAJOR(version)) + "." +
                                 std::to_string(GLAD_VERSION_MINOR(version)));
    }
    g_loaded = which;
}

void forgetGlLoader(GlLoader which) {
    if (g_loaded == which) g_loaded = GlLoader::None;
}

}  // namespace sph::render::detail
