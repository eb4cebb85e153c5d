// Where a rigid solid is and how it moves: a position and an orientation, with the linear
// velocity of its origin and its angular velocity. Pure geometry (no solver, GL or Lua).
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace sph::shapes {

// An axis-aligned box; empty when lo > hi on an axis.
struct Bounds {
    glm::vec3 lo{0.0f}, hi{0.0f};
    glm::vec3 size() const { return hi - lo; }
    glm::vec3 center() const { return 0.5f * (lo + hi); }
    bool contains(const glm::vec3& p) const {
        return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z;
    }
    Bounds grown(float by) const { return {lo - glm::vec3(by), hi + glm::vec3(by)}; }
};

struct RigidPose {
    glm::vec3 position{0.0f};                     // world position of the solid's local origin
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // local -> world (unit)
    glm::vec3 velocity{0.0f};                     // of the local origin, m/s
    glm::vec3 angularVelocity{0.0f};              // world axes, rad/s

    glm::vec3 toLocal(const glm::vec3& x) const { return glm::conjugate(rotation) * (x - position); }
    glm::vec3 toWorld(const glm::vec3& p) const { return rotation * p + position; }
    glm::vec3 directionToWorld(const glm::vec3& d) const { return rotation * d; }
    // Velocity of the solid's material at world point x.
    glm::vec3 velocityAt(const glm::vec3& x) const { return velocity + glm::cross(angularVelocity, x - position); }
};

// Rotation by angle (radians) about axis (any length > 0; a zero axis gives the identity).
glm::quat axisAngle(const glm::vec3& axis, float angle);

// The angular velocity (world axes) that turns q0 into q1 in dt at a constant rate.
glm::vec3 angularVelocityBetween(const glm::quat& q0, const glm::quat& q1, float dt);

// World bounds of local bounds b under pose (the box around its eight turned corners).
Bounds worldBounds(const Bounds& local, const RigidPose& pose);

}  // namespace sph::shapes
