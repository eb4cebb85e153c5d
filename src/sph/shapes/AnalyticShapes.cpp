#include "AnalyticShapes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace sph::shapes {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
    char buf[128];
    std::snprintf(buf, sizeof buf, format, a, b, c);
    return buf;
}

// A unit vector perpendicular-ish fallback for points exactly on an axis or centre.
glm::vec3 safeNormalize(const glm::vec3& v, const glm::vec3& fallback) {
    const float len = glm::length(v);
    return len > 1e-20f ? v / len : fallback;
}

// Appends a surface of revolution about y: a profile of (radius, y, normal radial part, normal
// y part) points, swept through `segments` steps. Rings are joined in profile order.
struct ProfilePoint { float radius, y, nr, ny; };

void addRevolution(SurfaceMesh& m, const std::vector<ProfilePoint>& profile, int segments) {
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    const auto ring = static_cast<std::uint32_t>(segments + 1);
    for (const ProfilePoint& pp : profile)
        for (int s = 0; s <= segments; ++s) {
            const float a = 2.0f * kPi * static_cast<float>(s) / static_cast<float>(segments);
            const float c = std::cos(a), sn = std::sin(a);
            m.positions.emplace_back(pp.radius * c, pp.y, pp.radius * sn);
            m.normals.push_back(glm::normalize(glm::vec3(pp.nr * c, pp.ny, pp.nr * sn)));
        }
    // Profile runs from bottom to top; with x = r cos a, z = r sin a this winding faces outward.
    for (std::uint32_t k = 0; k + 1 < profile.size(); ++k)
        for (std::uint32_t s = 0; s < static_cast<std::uint32_t>(segments); ++s) {
            const std::uint32_t a = base + k * ring + s, b = a + 1, c = a + ring, d = c + 1;
            m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
        }
}

}  // namespace

// --- sphere --------------------------------------------------------------------------------

Sphere::Sphere(float radius) : r_(radius) {
    if (!(radius > 0.0f) || !std::isfinite(radius)) throw std::invalid_argument("sphere radius must be > 0");
}

ShapeSample Sphere::sample(const glm::vec3& p) const {
    const float len = glm::length(p);
    return {len - r_, safeNormalize(p, glm::vec3(0.0f, 1.0f, 0.0f)), 1.0f / r_};
}

Bounds Sphere::localBounds() const { return {glm::vec3(-r_), glm::vec3(r_)}; }

SurfaceMesh Sphere::surface() const {
    SurfaceMesh m;
    const int rings = 24, segments = 48;
    std::vector<ProfilePoint> profile;
    for (int k = 0; k <= rings; ++k) {
        const float phi = -0.5f * kPi + kPi * static_cast<float>(k) / rings;
        profile.push_back({r_ * std::cos(phi), r_ * std::sin(phi), std::cos(phi), std::sin(phi)});
    }
    addRevolution(m, profile, segments);
    return m;
}

double Sphere::volume() const { return 4.0 / 3.0 * std::numbers::pi * double(r_) * r_ * r_; }
std::string Sphere::describe() const { return fmt("sphere r = %g", r_); }

// --- capsule -------------------------------------------------------------------------------

Capsule::Capsule(float radius, float halfLength) : r_(radius), l_(halfLength) {
    if (!(radius > 0.0f) || !std::isfinite(radius)) throw std::invalid_argument("capsule radius must be > 0");
    if (!(halfLength >= 0.0f) || !std::isfinite(halfLength))
        throw std::invalid_argument("capsule length must be >= 0");
}

ShapeSample Capsule::sample(const glm::vec3& p) const {
    const glm::vec3 q = p - glm::vec3(0.0f, std::clamp(p.y, -l_, l_), 0.0f);
    const float len = glm::length(q);
    // The caps are half spheres, the middle a cylinder.
    return {len - r_, safeNormalize(q, glm::vec3(1.0f, 0.0f, 0.0f)), (std::abs(p.y) > l_ ? 1.0f : 0.5f) / r_};
}

Bounds Capsule::localBounds() const { return {glm::vec3(-r_, -l_ - r_, -r_), glm::vec3(r_, l_ + r_, r_)}; }

SurfaceMesh Capsule::surface() const {
    SurfaceMesh m;
    const int cap = 12, segments = 48;
    std::vector<ProfilePoint> profile;
    for (int k = 0; k <= cap; ++k) {  // bottom hemisphere, pole to equator
        const float phi = -0.5f * kPi + 0.5f * kPi * static_cast<float>(k) / cap;
        profile.push_back({r_ * std::cos(phi), -l_ + r_ * std::sin(phi), std::cos(phi), std::sin(phi)});
    }
    for (int k = 0; k <= cap; ++k) {  // top hemisphere, equator to pole
        const float phi = 0.5f * kPi * static_cast<float>(k) / cap;
        profile.push_back({r_ * std::cos(phi), l_ + r_ * std::sin(phi), std::cos(phi), std::sin(phi)});
    }
    addRevolution(m, profile, segments);
    return m;
}

double Capsule::volume() const {
    const double r = r_, l = l_;
    return std::numbers::pi * r * r * (2.0 * l + 4.0 / 3.0 * r);
}
std::string Capsule::describe() const { return fmt("capsule r = %g, length = %g", r_, 2.0 * l_); }

// --- cylinder ------------------------------------------------------------------------------

Cylinder::Cylinder(float radius, float halfLength) : r_(radius), l_(halfLength) {
    if (!(radius > 0.0f) || !std::isfinite(radius)) throw std::invalid_argument("cylinder radius must be > 0");
    if (!(halfLength > 0.0f) || !std::isfinite(halfLength))
        throw std::invalid_argument("cylinder length must be > 0");
}

ShapeSample Cylinder::sample(const glm::vec3& p) const {
    const float rho = std::sqrt(p.x * p.x + p.z * p.z);
    const glm::vec3 radial = rho > 1e-20f ? glm::vec3(p.x / rho, 0.0f, p.z / rho) : glm::vec3(1.0f, 0.0f, 0.0f);
    const glm::vec3 axial(0.0f, p.y >= 0.0f ? 1.0f : -1.0f, 0.0f);
    const float dr = rho - r_, dy = std::abs(p.y) - l_;
    if (dr > 0.0f && dy > 0.0f) {  // beyond the rim: nearest point is on the circle edge
        const float len = std::sqrt(dr * dr + dy * dy);
        return {len, (dr * radial + dy * axial) / len};  // an edge: treated as flat
    }
    // Outside or inside, the nearest face: the side (curved) or a cap (flat).
    return dr > dy ? ShapeSample{dr, radial, 0.5f / r_} : ShapeSample{dy, axial};
}

Bounds Cylinder::localBounds() const { return {glm::vec3(-r_, -l_, -r_), glm::vec3(r_, l_, r_)}; }

SurfaceMesh Cylinder::surface() const {
    SurfaceMesh m;
    const int segments = 48;
    addRevolution(m, {{r_, -l_, 1.0f, 0.0f}, {r_, l_, 1.0f, 0.0f}}, segments);
    // Caps: a fan each, with their own vertices so the rim stays sharp.
    for (float side : {-1.0f, 1.0f}) {
        const auto centre = static_cast<std::uint32_t>(m.positions.size());
        m.positions.emplace_back(0.0f, side * l_, 0.0f);
        m.normals.emplace_back(0.0f, side, 0.0f);
        for (int s = 0; s <= segments; ++s) {
            const float a = 2.0f * kPi * static_cast<float>(s) / segments;
            m.positions.emplace_back(r_ * std::cos(a), side * l_, r_ * std::sin(a));
            m.normals.emplace_back(0.0f, side, 0.0f);
        }
        for (std::uint32_t s = 0; s < static_cast<std::uint32_t>(segments); ++s) {
            const std::uint32_t a = centre + 1 + s, b = a + 1;
            if (side > 0.0f) m.indices.insert(m.indices.end(), {centre, b, a});
            else m.indices.insert(m.indices.end(), {centre, a, b});
        }
    }
    return m;
}

double Cylinder::volume() const { return std::numbers::pi * double(r_) * r_ * 2.0 * l_; }
std::string Cylinder::describe() const { return fmt("cylinder r = %g, length = %g", r_, 2.0 * l_); }

// --- cuboid --------------------------------------------------------------------------------

Cuboid::Cuboid(const glm::vec3& halfExtents) : he_(halfExtents) {
    for (int a = 0; a < 3; ++a)
        if (!(halfExtents[a] > 0.0f) || !std::isfinite(halfExtents[a]))
            throw std::invalid_argument("box size must be > 0 on every axis");
}

ShapeSample Cuboid::sample(const glm::vec3& p) const {
    const glm::vec3 sign(p.x >= 0.0f ? 1.0f : -1.0f, p.y >= 0.0f ? 1.0f : -1.0f, p.z >= 0.0f ? 1.0f : -1.0f);
    const glm::vec3 q = glm::abs(p) - he_;
    const glm::vec3 outside = glm::max(q, glm::vec3(0.0f));
    const float outLen = glm::length(outside);
    if (outLen > 0.0f) return {outLen, outside / outLen * sign};
    int axis = 0;  // inside (or on the surface): the nearest face
    if (q.y > q[axis]) axis = 1;
    if (q.z > q[axis]) axis = 2;
    glm::vec3 n(0.0f);
    n[axis] = sign[axis];
    return {q[axis], n};
}

Bounds Cuboid::localBounds() const { return {-he_, he_}; }

SurfaceMesh Cuboid::surface() const {
    SurfaceMesh m;
    for (int axis = 0; axis < 3; ++axis)
        for (float side : {-1.0f, 1.0f}) {
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;  // (u, v, axis) is right-handed
            glm::vec3 n(0.0f);
            n[axis] = side;
            const auto base = static_cast<std::uint32_t>(m.positions.size());
            for (int c = 0; c < 4; ++c) {
                glm::vec3 p;
                p[axis] = side * he_[axis];
                p[u] = ((c == 1 || c == 2) ? 1.0f : -1.0f) * he_[u];
                p[v] = (c >= 2 ? 1.0f : -1.0f) * he_[v];
                m.positions.push_back(p);
                m.normals.push_back(n);
            }
            // Corners go (-,-), (+,-), (+,+), (-,+) in (u, v): counter-clockwise seen from +axis.
            if (side > 0.0f) m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
            else m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
        }
    return m;
}

double Cuboid::volume() const { return 8.0 * double(he_.x) * he_.y * he_.z; }
std::string Cuboid::describe() const { return fmt("box %g x %g x %g", 2.0 * he_.x, 2.0 * he_.y, 2.0 * he_.z); }

}  // namespace sph::shapes
