// Small scenes built in code for the solver's tests.
#pragma once

#include <string_view>

#include "Solver.h"

namespace sph::test {

// A block of fluid on a cubic lattice inside the box [0, boxMax], with the given preset.
inline SceneDesc blockInBox(glm::vec3 fluidMin, glm::vec3 fluidMax, double spacing, glm::vec3 boxMax,
                            std::string_view presetName = "paper", double expectedSpeed = 2.0) {
    SceneDesc sc;
    sc.params = *preset(presetName, spacing, expectedSpeed);
    sc.planes = boxPlanes({0, 0, 0}, boxMax);
    FluidBlock b;
    b.min = fluidMin;
    b.max = fluidMax;
    b.spacing = spacing;
    sc.fluids.push_back(b);
    return sc;
}

}  // namespace sph::test
