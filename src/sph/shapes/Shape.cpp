#include "Shape.h"

namespace sph::shapes {

std::shared_ptr<const SurfaceMesh> Shape::drawSurface() const {
    std::call_once(surfaceOnce_, [this] { surface_ = std::make_shared<const SurfaceMesh>(surface()); });
    return surface_;
}

Contact contactAt(const Shape& shape, const RigidPose& pose, const glm::vec3& x) {
    const ShapeSample s = shape.sample(pose.toLocal(x));
    Contact c;
    c.distance = s.distance;
    c.normal = pose.directionToWorld(s.normal);
    c.velocity = pose.velocityAt(x);
    c.curvature = s.curvature;
    return c;
}

}  // namespace sph::shapes
