#include "ImageWriter.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

// The implementation is compiled here, with internal linkage: libstb also exports these
// functions, and static copies cannot collide with it or with another user of the header.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb_image_write.h>

namespace sph::render {

void writePng(const std::filesystem::path& path, int width, int height, const std::vector<std::uint8_t>& rgba) {
    const std::string name = path.string();
    if (width <= 0 || height <= 0 ||
        rgba.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4)
        throw std::runtime_error("cannot write " + name + ": " + std::to_string(rgba.size()) +
                                 " bytes do not make a " + std::to_string(width) + "x" +
                                 std::to_string(height) + " RGBA image");
    errno = 0;
    if (!stbi_write_png(name.c_str(), width, height, 4, rgba.data(), width * 4)) {
        const std::string why = errno ? std::strerror(errno) : "write failed";
        throw std::runtime_error("cannot write " + name + ": " + why);
    }
}

}  // namespace sph::render
