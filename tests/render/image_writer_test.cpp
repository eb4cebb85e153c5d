// PNG output, read back with stb_image.
#include <doctest/doctest.h>

#include <stb_image.h>

#include "ImageWriter.h"
#include "RenderTestUtil.h"

using namespace sph::render;

TEST_CASE("a written PNG reads back pixel for pixel") {
    rtest::TempDir dir;
    const int w = 5, h = 3;
    std::vector<std::uint8_t> rgba(w * h * 4);
    for (std::size_t i = 0; i < rgba.size(); ++i) rgba[i] = static_cast<std::uint8_t>(i * 7);
    for (std::size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;
    const auto path = dir.path / "frame.png";
    writePng(path, w, h, rgba);

    int rw = 0, rh = 0, channels = 0;
    unsigned char* data = stbi_load(path.string().c_str(), &rw, &rh, &channels, 4);
    REQUIRE(data != nullptr);
    CHECK(rw == w);
    CHECK(rh == h);
    CHECK(std::vector<std::uint8_t>(data, data + rgba.size()) == rgba);
    stbi_image_free(data);
}

TEST_CASE("PNG errors name the path") {
    rtest::TempDir dir;
    const auto missingDir = dir.path / "no-such-dir" / "frame.png";
    CHECK_THROWS_WITH_AS(writePng(missingDir, 1, 1, {0, 0, 0, 255}), doctest::Contains(missingDir.string().c_str()),
                         std::runtime_error);
    CHECK_THROWS_WITH_AS(writePng(dir.path / "short.png", 2, 2, {0, 0, 0, 255}), doctest::Contains("short.png"),
                         std::runtime_error);
}
