// Image files of rendered frames.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace sph::render {

// Writes width x height RGBA8 pixels, rows top-down, as a PNG. Throws std::runtime_error
// naming the path when the size does not match or the file cannot be written.
void writePng(const std::filesystem::path& path, int width, int height, const std::vector<std::uint8_t>& rgba);

}  // namespace sph::render
