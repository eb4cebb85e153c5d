#include "Pose.h"

#include <cmath>

namespace sph::shapes {

glm::quat axisAngle(const glm::vec3& axis, float angle) {
    const float len = glm::length(axis);
    if (!(len > 0.0f)) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
    return glm::angleAxis(angle, axis / len);
}

glm::vec3 angularVelocityBetween(const glm::quat& q0, const glm::quat& q1, float dt) {
    // dq = q1 q0^-1 is the turn in world axes; take the short way round (q and -q are equal).
    glm::quat dq = q1 * glm::conjugate(q0);
    if (dq.w < 0.0f) dq = -dq;
    const glm::vec3 v(dq.x, dq.y, dq.z);
    const float s = glm::length(v);
    if (!(s > 1e-12f) || !(dt > 0.0f)) return glm::vec3(0.0f);
    const float angle = 2.0f * std::atan2(s, dq.w);
    return v / s * (angle / dt);
}

Bounds worldBounds(const Bounds& local, const RigidPose& pose) {
    Bounds out{glm::vec3(INFINITY), glm::vec3(-INFINITY)};
    for (int c = 0; c < 8; ++c) {
        const glm::vec3 p((c & 1) ? local.hi.x : local.lo.x, (c & 2) ? local.hi.y : local.lo.y,
                          (c & 4) ? local.hi.z : local.lo.z);
        const glm::vec3 w = pose.toWorld(p);
        out.lo = glm::min(out.lo, w);
        out.hi = glm::max(out.hi, w);
    }
    return out;
}

}  // namespace sph::shapes
