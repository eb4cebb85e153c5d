// A closed triangle mesh as a solid: its signed distance sampled on a regular grid.
//
// The grid's nodes hold the exact signed distance (MeshDistance) and a query interpolates them
// trilinearly, with the normal from the interpolant's gradient: O(1) per query whatever the
// mesh's size, which matters because every fluid particle near a solid asks every step.
// A plane's distance is linear, so flat faces come out exact; the error is at edges and
// corners, of the order of a cell (the solid's edges are rounded by about a cell).
//
// Resolution: the default cell is a quarter of the smoothing radius h (half a particle spacing
// at the usual h = 2 spacings). The boundary terms vary over one h, which then spans four cells,
// and a part one spacing thick still has a row of nodes inside it, so thin parts do not vanish.
// The grid extends a band of h plus two cells beyond the mesh (no contact is farther than h);
// outside it the distance is the band's value plus the distance to the grid's box.
#pragma once

#include <memory>
#include <vector>

#include "Shape.h"
#include "TriangleMesh.h"

namespace sph::shapes {

class MeshShape final : public Shape {
public:
    // Samples at most this many nodes (64 MB of floats); more is a MeshError suggesting a
    // coarser cell.
    static constexpr std::size_t kMaxSamples = 16'000'000;

    // mesh must be closed (loadObj checks it); cell > 0 and band >= 0 in the mesh's units.
    MeshShape(std::shared_ptr<const TriangleMesh> mesh, float cell, float band);

    ShapeSample sample(const glm::vec3& p) const override;
    Bounds localBounds() const override { return meshBounds_; }
    SurfaceMesh surface() const override;
    double volume() const override { return volume_; }
    std::string describe() const override;

    const TriangleMesh& mesh() const { return *mesh_; }
    const std::shared_ptr<const TriangleMesh>& meshPtr() const { return mesh_; }
    float cell() const { return cell_; }
    float band() const { return band_; }
    glm::ivec3 samples() const { return n_; }

private:
    float node(int i, int j, int k) const {
        return values_[(static_cast<std::size_t>(k) * n_.y + j) * n_.x + i];
    }

    std::shared_ptr<const TriangleMesh> mesh_;
    Bounds meshBounds_;
    glm::vec3 origin_{0.0f};  // position of node (0, 0, 0)
    float cell_ = 0.0f, band_ = 0.0f;
    glm::ivec3 n_{0};
    std::vector<float> values_;
    double volume_ = 0.0;
};

}  // namespace sph::shapes
