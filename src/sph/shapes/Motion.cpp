#include "Motion.h"

#include <algorithm>

namespace sph {

ObstaclePose evaluateMotion(const ObstacleDesc& d, double t) {
    ObstaclePose pose;
    if (d.motion) {
        pose = d.motion(t);
        if (!pose.hasVelocity || !pose.hasAngularVelocity) {
            // Central differences of the scene's motion (one-sided at t = 0).
            const double eps = 1e-4;
            const double t0 = std::max(0.0, t - eps), t1 = t + eps;
            const ObstaclePose a = d.motion(t0), b = d.motion(t1);
            const float span = static_cast<float>(t1 - t0);
            if (!pose.hasVelocity) pose.velocity = (b.position - a.position) / span;
            if (!pose.hasAngularVelocity) pose.angularVelocity = shapes::angularVelocityBetween(a.rotation, b.rotation, span);
        }
    }
    pose.hasVelocity = true;
    pose.hasAngularVelocity = true;
    pose.position += d.position;  // from displacement to centre
    pose.rotation = glm::normalize(pose.rotation * d.rotation);
    return pose;
}

}  // namespace sph
