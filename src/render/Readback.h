// Reading the framebuffer back into memory: the one place that calls glReadPixels and turns
// GL's bottom-up rows into the top-down rows that image files and video encoders expect.
#pragma once

#include <cstdint>
#include <vector>

namespace sph::render {

// A rectangle of the framebuffer in GL pixels, origin at the bottom-left corner.
struct PixelRect {
    int x = 0, y = 0, width = 0, height = 0;
};

// The default framebuffer's rect as RGBA8, rows top-down. Waits for rendering to finish. With
// opaque the alpha channel is set to 255 (a window's alpha is whatever blending left).
// The context must be current.
std::vector<std::uint8_t> readRgba(const PixelRect& rect, bool opaque = true);

// Reverses the order of the rows of a width x height RGBA8 image in place.
void flipRows(std::vector<std::uint8_t>& rgba, int width, int height);

}  // namespace sph::render
