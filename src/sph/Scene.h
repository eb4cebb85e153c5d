// A scene as plain data: what the Lua scene file declares, independent of Lua. How it is drawn
// (RenderOptions) is not the solver's business and lives in src/script/RenderOptions.h.
// src/script builds a SceneDesc from a file; tests build one directly.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "Params.h"
#include "Probes.h"

namespace sph {

// A boundary plane: points x with dot(normal, x) >= offset are inside. normal is unit length
// and points into the fluid domain.
struct Plane {
    glm::vec3 normal{0.0f, 1.0f, 0.0f};
    float offset = 0.0f;
    float signedDistance(const glm::vec3& x) const { return glm::dot(normal, x) - offset; }
};

// An axis-aligned box filled with fluid particles on a cubic lattice.
// Either count (exact number of particles; the spacing follows from the box volume) or
// spacing (the box is filled at that spacing) is given.
struct FluidBlock {
    glm::vec3 min{0.0f}, max{1.0f};
    long long count = 0;
    double spacing = 0.0;
    glm::vec3 velocity{0.0f};
    int line = 0;  // scene file line, for messages
};

// Where an obstacle is at time t: its displacement from ObstacleDesc::position and its
// velocity. If hasVelocity is false the solver differentiates the displacement.
struct ObstaclePose {
    glm::vec3 position{0.0f};
    glm::vec3 velocity{0.0f};
    bool hasVelocity = false;
};

// The motion of an obstacle, supplied by the scene (a Lua function, or C++ in tests).
// Called only from the simulation thread, between steps. It may throw std::runtime_error.
using ObstacleMotion = std::function<ObstaclePose(double t)>;

// A box made of particles (the paper's section 4.4): its particles take part in density and
// pressure and push the fluid, but they move only as the scene says.
struct ObstacleDesc {
    std::string name;
    glm::vec3 halfExtents{0.1f};  // box half size, around the pose position
    glm::vec3 position{0.0f};     // pose at t = 0 when there is no motion function
    double spacing = 0.0;         // particle spacing; 0 = the fluid's spacing
    ObstacleMotion motion;        // empty: the obstacle stands still at position
    int line = 0;
};

struct OutputOptions {
    double fps = 120.0;  // output frames per simulated second
    int frames = 240;    // frames to simulate when the command line does not say
};

// A parameter the scene declares for itself (e.g. "particles"), overridable by --set.
struct SceneParam {
    std::string name;
    double value = 0.0;
    double minValue = 0.0, maxValue = 0.0;
    std::string description;
};

struct SceneDesc {
    std::string name = "scene";
    std::string file;  // path of the scene file, "" when built in code
    SolverParams params;
    std::vector<Plane> planes;
    std::vector<FluidBlock> fluids;
    std::vector<ObstacleDesc> obstacles;
    OutputOptions output;
    std::vector<SceneParam> sceneParams;
    std::vector<ProbeDesc> probes;  // pressure, height and force probes (Probes.h)
    double probeRate = 0.0;         // samples per simulated second; 0: every step
};

// Six inward-facing planes bounding the box [lo, hi].
std::vector<Plane> boxPlanes(const glm::vec3& lo, const glm::vec3& hi);

}  // namespace sph
