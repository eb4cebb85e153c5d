#include "MeshShape.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sph::shapes {

MeshShape::MeshShape(std::shared_ptr<const TriangleMesh> mesh, float cell, float band)
    : mesh_(std::move(mesh)), cell_(cell), band_(band) {
    if (!mesh_) throw MeshError("no mesh");
    if (!(cell > 0.0f) || !std::isfinite(cell)) throw MeshError("the distance grid's cell must be > 0");
    if (!(band >= 0.0f) || !std::isfinite(band)) throw MeshError("the distance grid's band must be >= 0");
    if (auto err = closedError(*mesh_)) throw MeshError(*err);
    meshBounds_ = mesh_->bounds();
    volume_ = mesh_->signedVolume();
    if (!(volume_ > 0.0)) throw MeshError("the mesh's triangles face inward (or enclose no volume)");
    const float pad = band + 2.0f * cell;
    origin_ = meshBounds_.lo - glm::vec3(pad);
    const glm::vec3 span = meshBounds_.size() + glm::vec3(2.0f * pad);
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
        n_[a] = static_cast<int>(std::ceil(span[a] / cell)) + 1;
        total *= n_[a];
    }
    if (total > static_cast<double>(kMaxSamples)) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "the mesh (%g x %g x %g) needs %.3g distance samples at a cell of %g, more than %zu: "
                      "give a coarser cell, or a smaller scale",
                      meshBounds_.size().x, meshBounds_.size().y, meshBounds_.size().z, total, cell, kMaxSamples);
        throw MeshError(buf);
    }
    values_.resize(static_cast<std::size_t>(total));
    const MeshDistance exact(*mesh_);
    const int nx = n_.x, ny = n_.y, nz = n_.z;
#pragma omp parallel for schedule(dynamic, 1)
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const glm::dvec3 p = glm::dvec3(origin_) + glm::dvec3(i, j, k) * static_cast<double>(cell_);
                values_[(static_cast<std::size_t>(k) * ny + j) * nx + i] = static_cast<float>(exact.signedDistance(p));
            }
}

ShapeSample MeshShape::sample(const glm::vec3& p) const {
    // Clamp into the grid; beyond it, add the distance to the grid's box.
    const glm::vec3 hi = origin_ + glm::vec3(n_ - 1) * cell_;
    const glm::vec3 q = glm::clamp(p, origin_, hi);
    const float outside = glm::length(p - q);
    const glm::vec3 g = (q - origin_) / cell_;
    glm::ivec3 c = glm::clamp(glm::ivec3(glm::floor(g)), glm::ivec3(0), n_ - 2);
    const glm::vec3 f = g - glm::vec3(c);
    const float v000 = node(c.x, c.y, c.z), v100 = node(c.x + 1, c.y, c.z);
    const float v010 = node(c.x, c.y + 1, c.z), v110 = node(c.x + 1, c.y + 1, c.z);
    const float v001 = node(c.x, c.y, c.z + 1), v101 = node(c.x + 1, c.y, c.z + 1);
    const float v011 = node(c.x, c.y + 1, c.z + 1), v111 = node(c.x + 1, c.y + 1, c.z + 1);
    const float x00 = v000 + f.x * (v100 - v000), x10 = v010 + f.x * (v110 - v010);
    const float x01 = v001 + f.x * (v101 - v001), x11 = v011 + f.x * (v111 - v011);
    const float y0 = x00 + f.y * (x10 - x00), y1 = x01 + f.y * (x11 - x01);
    const float d = y0 + f.z * (y1 - y0);
    // The interpolant's gradient.
    const float gx = ((1 - f.y) * (1 - f.z) * (v100 - v000) + f.y * (1 - f.z) * (v110 - v010) +
                      (1 - f.y) * f.z * (v101 - v001) + f.y * f.z * (v111 - v011));
    const float gy = (1 - f.z) * (x10 - x00) + f.z * (x11 - x01);
    const float gz = y1 - y0;
    glm::vec3 grad(gx, gy, gz);
    const float len = glm::length(grad);
    glm::vec3 n = len > 1e-12f ? grad / len : glm::vec3(0.0f, 1.0f, 0.0f);
    if (outside > 0.0f) n = glm::normalize(n * std::max(d, 0.0f) + (p - q));
    return {d + outside, n};
}

SurfaceMesh MeshShape::surface() const {
    // Flat shading: three vertices of its own per triangle.
    SurfaceMesh m;
    const TriangleMesh& mesh = *mesh_;
    m.positions.reserve(3 * mesh.triangles.size());
    m.normals.reserve(3 * mesh.triangles.size());
    m.indices.reserve(3 * mesh.triangles.size());
    for (const glm::uvec3& t : mesh.triangles) {
        const glm::vec3 a = mesh.vertices[t.x], b = mesh.vertices[t.y], c = mesh.vertices[t.z];
        const glm::vec3 cr = glm::cross(b - a, c - a);
        const float len = glm::length(cr);
        const glm::vec3 n = len > 0.0f ? cr / len : glm::vec3(0.0f, 1.0f, 0.0f);
        for (const glm::vec3& v : {a, b, c}) {
            m.indices.push_back(static_cast<std::uint32_t>(m.positions.size()));
            m.positions.push_back(v);
            m.normals.push_back(n);
        }
    }
    return m;
}

std::string MeshShape::describe() const {
    char buf[160];
    std::snprintf(buf, sizeof buf, "mesh of %zu triangles, %d x %d x %d distance samples at %g",
                  mesh_->triangles.size(), n_.x, n_.y, n_.z, cell_);
    return buf;
}

}  // namespace sph::shapes
