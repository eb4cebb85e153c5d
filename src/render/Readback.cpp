#include "Readback.h"

#include "GlLoader.h"  // glad first

#include <algorithm>
#include <cstring>

namespace sph::render {

void flipRows(std::vector<std::uint8_t>& rgba, int width, int height) {
    const std::size_t row = static_cast<std::size_t>(width) * 4;
    if (rgba.size() < row * height) return;
    for (int y = 0; y < height / 2; ++y)
        std::swap_ranges(rgba.begin() + static_cast<std::ptrdiff_t>(row * y),
                         rgba.begin() + static_cast<std::ptrdiff_t>(row * (y + 1)),
                         rgba.begin() + static_cast<std::ptrdiff_t>(row * (height - 1 - y)));
}

std::vector<std::uint8_t> readRgba(const PixelRect& r, bool opaque) {
    const int w = std::max(r.width, 0), h = std::max(r.height, 0);
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w) * h * 4);
    if (rgba.empty()) return rgba;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(r.x, r.y, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    flipRows(rgba, w, h);  // GL's origin is the bottom-left corner
    if (opaque)
        for (std::size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;
    return rgba;
}

}  // namespace sph::render
