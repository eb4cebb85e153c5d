// Shapes with a closed-form signed distance, all centred on their local origin. The long axis
// of a capsule or cylinder is the local y axis; a pose turns it.
#pragma once

#include "Shape.h"

namespace sph::shapes {

class Sphere final : public Shape {
public:
    explicit Sphere(float radius);  // throws std::invalid_argument unless radius > 0
    ShapeSample sample(const glm::vec3& p) const override;
    Bounds localBounds() const override;
    SurfaceMesh surface() const override;
    double volume() const override;
    std::string describe() const override;
    float radius() const { return r_; }

private:
    float r_;
};

// The points within radius of the segment from (0, -halfLength, 0) to (0, halfLength, 0).
class Capsule final : public Shape {
public:
    Capsule(float radius, float halfLength);  // radius > 0, halfLength >= 0
    ShapeSample sample(const glm::vec3& p) const override;
    Bounds localBounds() const override;
    SurfaceMesh surface() const override;
    double volume() const override;
    std::string describe() const override;

private:
    float r_, l_;
};

// A solid circular cylinder with flat caps at y = -halfLength and y = halfLength.
class Cylinder final : public Shape {
public:
    Cylinder(float radius, float halfLength);  // both > 0
    ShapeSample sample(const glm::vec3& p) const override;
    Bounds localBounds() const override;
    SurfaceMesh surface() const override;
    double volume() const override;
    std::string describe() const override;

private:
    float r_, l_;
};

// The box |x| <= halfExtents.x, |y| <= .y, |z| <= .z; a pose makes it an oriented box.
class Cuboid final : public Shape {
public:
    explicit Cuboid(const glm::vec3& halfExtents);  // every component > 0
    ShapeSample sample(const glm::vec3& p) const override;
    Bounds localBounds() const override;
    SurfaceMesh surface() const override;
    double volume() const override;
    std::string describe() const override;
    const glm::vec3& halfExtents() const { return he_; }

private:
    glm::vec3 he_;
};

}  // namespace sph::shapes
