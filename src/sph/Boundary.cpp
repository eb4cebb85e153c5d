#include "Boundary.h"

namespace sph {

void BoundarySet::setPlanes(const std::vector<Plane>& planes) { planes_ = planes; }

void BoundaryContacts::build(const BoundarySet& solids, const std::vector<glm::vec3>& position,
                             const std::vector<std::uint8_t>& kind, float h) {
    // Two passes (count, then fill) so every particle's contacts are written by one thread in
    // a fixed order: the result does not depend on the thread count.
    const std::size_t n = position.size();
    count_.resize(n);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t c = 0;
        // Obstacle particles feel the planes only (their share of the kernel, as in the paper's
        // scene); shaped solids act on the fluid.
        auto count = [&](const BoundaryContact&) { ++c; };
        solids.forEachPlane(position[i], h, count);
        if (!kind[i]) solids.forEachOther(position[i], h, count);
        count_[i] = c;
    }
    start_.resize(n + 1);
    start_[0] = 0;
    for (std::size_t i = 0; i < n; ++i) start_[i + 1] = start_[i] + count_[i];
    contacts_.resize(start_[n]);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (!count_[i]) continue;
        BoundaryContact* out = contacts_.data() + start_[i];
        auto emit = [&](const BoundaryContact& c) { *out++ = c; };
        solids.forEachPlane(position[i], h, emit);
        if (!kind[i]) solids.forEachOther(position[i], h, emit);
    }
}

}  // namespace sph
