#include "Neighbors.h"

#include "Simd.h"

#include <algorithm>

#include "Csr.h"

namespace sph {

const std::vector<std::uint32_t>* NeighborSearch::build(GridKind kind, const std::vector<glm::vec3>& position,
                                                        float h) {
    kind_ = kind;
    h_ = h;
    listsBuilt_ = false;
    if (kind == GridKind::Hash) {
        hash_.build(position, h);
        return nullptr;
    }
    sorted_.build(position, h);
    return &sorted_.order();
}

void NeighborSearch::finishBuild(const float* xs, const float* ys, const float* zs, std::size_t n, bool withLists) {
    if (kind_ == GridKind::Hash || !withLists) return;
    // Lists from the sorted grid's ranges in one pass (buildCsr), the candidates tested kLanes
    // at a time (a group may run into the padding past the last particle): the scalar
    // count-then-fill passes were 18 % of a DFSPH step on the water dam break. Each list is in
    // index order, the same for any thread count.
    const float h2 = h_ * h_;
    using simd::vf;
    const vf H2 = simd::splat(h2);
    buildCsr(n, start_, list_, buffers_, count_, [&](std::size_t i, std::vector<std::uint32_t>& out) {
        const vf x = simd::splat(xs[i]), y = simd::splat(ys[i]), z = simd::splat(zs[i]);
        const auto self = static_cast<std::uint32_t>(i);
        sorted_.forEachRange(glm::vec3(xs[i], ys[i], zs[i]), [&](std::uint32_t rb, std::uint32_t re) {
            for (std::uint32_t k = rb; k < re; k += simd::kLanes) {
                const vf dx = x - simd::load(xs + k), dy = y - simd::load(ys + k), dz = z - simd::load(zs + k);
                unsigned m = simd::bits((dx * dx + dy * dy + dz * dz) < H2) &
                             simd::bits(simd::firstLanes(static_cast<std::ptrdiff_t>(re - k)));
                if (self >= k && self < k + simd::kLanes) m &= ~(1u << (self - k));
                while (m) {
                    out.push_back(k + static_cast<std::uint32_t>(__builtin_ctz(m)));
                    m &= m - 1;
                }
            }
        });
    }, HashGrid::kListPadding, static_cast<std::uint32_t>(n));
    listsBuilt_ = true;
}

std::size_t NeighborSearch::memoryBytes() const {
    std::size_t bytes = (start_.capacity() + list_.capacity() + count_.capacity()) * sizeof(std::uint32_t);
    for (const auto& b : buffers_) bytes += b.capacity() * sizeof(std::uint32_t);
    return bytes + (kind_ == GridKind::Hash ? hash_.memoryBytes() : sorted_.memoryBytes());
}

}  // namespace sph
