// Image files of rendered frames.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace sph::render {

// Writes width x height RGBA8 pixels, rows top-down, as a PNG, whole or not at all (a
// temporary file renamed onto path, which must be a regular file or absent). Throws
// std::runtime_error naming the path when the size does not match, sph::WriteError when the
// file cannot be written.
void writePng(const std::filesystem::path& path, int width, int height, const std::vector<std::uint8_t>& rgba);

}  // namespace sph::render
