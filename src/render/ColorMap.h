// Colours for particles and the legend. The scalar map is viridis: perceptually uniform, so
// equal steps of the field look like equal steps of colour, and readable by colour-blind
// viewers and in greyscale. The same table feeds the shader (as a 1D texture) and the legend,
// so the two always agree.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace sph::render::colormap {

// Viridis at t in [0, 1] (clamped), as sRGB-encoded RGB in [0, 1]: the values go to the image as they are.
glm::vec3 viridis(float t);

// n samples of viridis from t = 0 to t = 1 as RGBA8, for a 1D texture.
std::vector<std::uint8_t> viridisRgba(int n);

// Colours when the particles are coloured by kind (ColorBy::Kind).
glm::vec3 kindColor(std::uint8_t kind);

// Obstacle particles when the colour shows a fluid field: their speed or pressure would only
// distract from the fluid's.
constexpr glm::vec3 kObstacleGrey{0.55f, 0.55f, 0.57f};

}  // namespace sph::render::colormap
