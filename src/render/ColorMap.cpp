#include "ColorMap.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace sph::render::colormap {

namespace {

// Viridis at t = 0, 1/8, ..., 1 (sRGB bytes of the published map). The map is smooth, so
// interpolating between nine stops is visually indistinguishable from the full table.
constexpr std::array<std::array<int, 3>, 9> kViridis = {{
    {68, 1, 84},
    {72, 40, 120},
    {62, 73, 137},
    {49, 104, 142},
    {38, 130, 142},
    {31, 158, 137},
    {53, 183, 121},
    {110, 206, 88},
    {253, 231, 37},
}};

glm::vec3 stop(std::size_t i) {
    return glm::vec3(kViridis[i][0], kViridis[i][1], kViridis[i][2]) / 255.0f;
}

}  // namespace

glm::vec3 viridis(float t) {
    if (!(t >= 0.0f)) t = 0.0f;  // also catches NaN
    t = std::min(t, 1.0f);
    const float x = t * static_cast<float>(kViridis.size() - 1);
    const std::size_t i = std::min(static_cast<std::size_t>(x), kViridis.size() - 2);
    return glm::mix(stop(i), stop(i + 1), x - static_cast<float>(i));
}

std::vector<std::uint8_t> viridisRgba(int n) {
    n = std::max(n, 2);
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(n) * 4);
    for (int i = 0; i < n; ++i) {
        const glm::vec3 c = viridis(static_cast<float>(i) / static_cast<float>(n - 1));
        for (int k = 0; k < 3; ++k)
            rgba[4 * i + k] = static_cast<std::uint8_t>(std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255.0f));
        rgba[4 * i + 3] = 255;
    }
    return rgba;
}

glm::vec3 kindColor(std::uint8_t kind) {
    // ParticleKind: 0 fluid, 1 obstacle.
    return kind == 0 ? glm::vec3(0.22f, 0.50f, 0.90f) : glm::vec3(0.90f, 0.55f, 0.20f);
}

}  // namespace sph::render::colormap
