#include "Boundary.h"

#include "Csr.h"

namespace sph {

void BoundarySet::setPlanes(const std::vector<Plane>& planes) { planes_ = planes; }

void BoundaryContacts::build(const BoundarySet& solids, const std::vector<glm::vec3>& position,
                             const std::vector<std::uint8_t>& kind, float h) {
    // One pass (buildCsr): every particle's contacts in a fixed order, for any thread count.
    buildCsr(position.size(), start_, contacts_, buffers_, count_,
             [&](std::size_t i, std::vector<BoundaryContact>& out) {
                 // Obstacle particles feel the planes only (their share of the kernel, as in the
                 // paper's scene); shaped solids act on the fluid.
                 auto emit = [&](const BoundaryContact& c) { out.push_back(c); };
                 solids.forEachPlane(position[i], h, emit);
                 if (!kind[i]) solids.forEachOther(position[i], h, emit);
             });
}

}  // namespace sph
