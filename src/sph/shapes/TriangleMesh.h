// Triangle meshes of solids: loading from Wavefront OBJ (tinyobjloader), welding, the checks a
// solid needs (closed, consistently oriented, outward), and exact closest-point queries.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "Pose.h"

namespace sph::shapes {

struct MeshError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct TriangleMesh {
    std::vector<glm::vec3> vertices;
    std::vector<glm::uvec3> triangles;  // counter-clockwise seen from outside

    Bounds bounds() const;
    double signedVolume() const;  // > 0 when the triangles face outward
};

// Reads every face of every object in an OBJ file (polygons are triangulated by the loader),
// scaled by scale about the file's origin, then welds it and checks it with closedError().
// A mesh that faces inward is turned out. Throws MeshError with a message that starts with
// the file name.
TriangleMesh loadObj(const std::filesystem::path& file, float scale = 1.0f);

// Merges vertices closer than tolerance and drops triangles that collapse to an edge or point.
void weld(TriangleMesh& mesh, float tolerance);

// Why mesh cannot bound a solid, or nothing: it has no triangles, an edge that belongs to one
// triangle (a hole), an edge shared by more than two (not a surface), or neighbours that wind
// opposite ways. The message names the count and the first offending edge's ends.
std::optional<std::string> closedError(const TriangleMesh& mesh);

// Exact distance queries against a closed mesh (bounding-volume tree, angle-weighted pseudo
// normals for the sign: Baerentzen & Aanaes 2005).
class MeshDistance {
public:
    explicit MeshDistance(const TriangleMesh& mesh);  // the mesh must pass closedError()
    ~MeshDistance();
    MeshDistance(MeshDistance&&) noexcept;
    // Signed distance (negative inside) from p to the surface.
    double signedDistance(const glm::dvec3& p) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace sph::shapes
