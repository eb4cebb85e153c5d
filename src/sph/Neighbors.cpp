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

void NeighborSearch::finishBuild(const std::vector<glm::vec3>& position, bool withLists) {
    if (kind_ == GridKind::Hash || !withLists) return;
    // Lists from the sorted grid's ranges in one pass (buildCsr), the candidates tested kLanes
    // at a time: the scalar count-then-fill passes were 18 % of a DFSPH step on the water dam
    // break. Each list is in index order, the same for any thread count.
    const std::size_t n = position.size();
    const float h2 = h_ * h_;
    // The candidates are tested kLanes at a time from coordinate arrays padded past the end
    // (a candidate group may run beyond the last particle).
    const std::size_t padded = n + simd::kLanes;
    xs_.resize(padded);
    ys_.resize(padded);
    zs_.resize(padded);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < padded; ++i) {
        const bool real = i < n;
        xs_[i] = real ? position[i].x : 1e18f;
        ys_[i] = real ? position[i].y : 1e18f;
        zs_[i] = real ? position[i].z : 1e18f;
    }
    using simd::vf;
    const vf H2 = simd::splat(h2);
    buildCsr(n, start_, list_, buffers_, count_, [&](std::size_t i, std::vector<std::uint32_t>& out) {
        const vf x = simd::splat(xs_[i]), y = simd::splat(ys_[i]), z = simd::splat(zs_[i]);
        const auto self = static_cast<std::uint32_t>(i);
        sorted_.forEachRange(position[i], [&](std::uint32_t rb, std::uint32_t re) {
            for (std::uint32_t k = rb; k < re; k += simd::kLanes) {
                const vf dx = x - simd::load(&xs_[k]), dy = y - simd::load(&ys_[k]), dz = z - simd::load(&zs_[k]);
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
    bytes += (xs_.capacity() + ys_.capacity() + zs_.capacity()) * sizeof(float);
    return bytes + (kind_ == GridKind::Hash ? hash_.memoryBytes() : sorted_.memoryBytes());
}

}  // namespace sph
