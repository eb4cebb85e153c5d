#include "Neighbors.h"

#include "Simd.h"

#include <algorithm>

#include <omp.h>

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
    // Lists from the sorted grid's ranges in two passes over the same contiguous block of
    // particles per thread. The first tests the candidates kLanes at a time (a group may run
    // into the padding past the last particle), counts, and keeps each group's lane mask (a
    // byte: ~30 a particle); the second replays the ranges and masks and packs the selected
    // indices straight into place. Each list is in index order, the same for any thread count.
    const float h2 = h_ * h_;
    using simd::vf;
    using simd::vi;
    const vf H2 = simd::splat(h2);
    const vi lane = simd::laneIndices();
    start_.resize(n + 1);
    const int threads = std::max(1, omp_get_max_threads());
    if (masks_.size() < static_cast<std::size_t>(threads)) masks_.resize(threads);
#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num(), nt = omp_get_num_threads();
        const std::size_t b = n * t / nt, e = n * (t + 1) / nt;
        // A local vector: the threads' vector objects share a cache line, and every push_back
        // would write it.
        std::vector<std::uint8_t> masks = std::move(masks_[t]);
        masks.clear();
        for (std::size_t i = b; i < e; ++i) {
            const vf x = simd::splat(xs[i]), y = simd::splat(ys[i]), z = simd::splat(zs[i]);
            const auto self = static_cast<std::uint32_t>(i);
            std::uint32_t c = 0;
            sorted_.forEachRange(glm::vec3(xs[i], ys[i], zs[i]), [&](std::uint32_t rb, std::uint32_t re) {
                for (std::uint32_t k = rb; k < re; k += simd::kLanes) {
                    const vf dx = x - simd::load(xs + k), dy = y - simd::load(ys + k), dz = z - simd::load(zs + k);
                    unsigned m = simd::bits((dx * dx + dy * dy + dz * dz) < H2) &
                                 simd::bits(simd::firstLanes(static_cast<std::ptrdiff_t>(re - k)));
                    if (self >= k && self < k + simd::kLanes) m &= ~(1u << (self - k));
                    masks.push_back(static_cast<std::uint8_t>(m));
                    c += static_cast<std::uint32_t>(__builtin_popcount(m));
                }
            });
            start_[i + 1] = c;  // the count, summed into the starts below
        }
#pragma omp barrier
#pragma omp single
        {
            start_[0] = 0;
            for (std::size_t i = 0; i < n; ++i) start_[i + 1] += start_[i];
            // Packing writes whole lane groups: the padding holds the last one's overhang.
            static_assert(HashGrid::kListPadding >= simd::kLanes);
            list_.resize(start_[n] + HashGrid::kListPadding);
        }
        std::size_t next = 0;
        std::uint32_t* out = list_.data() + start_[b];
        for (std::size_t i = b; i < e; ++i) {
            // A thread's last list packs entry by entry: its overhang would fall in the next
            // thread's first list.
            const bool last = i + 1 == e;
            sorted_.forEachRange(glm::vec3(xs[i], ys[i], zs[i]), [&](std::uint32_t rb, std::uint32_t re) {
                for (std::uint32_t k = rb; k < re; k += simd::kLanes) {
                    const unsigned m = masks[next++];
                    if (!last) out += simd::leftPack(lane + static_cast<int>(k), m, out);
                    else
                        for (unsigned r = m; r; r &= r - 1) *out++ = k + static_cast<std::uint32_t>(__builtin_ctz(r));
                }
            });
        }
        masks_[t] = std::move(masks);
    }
    std::fill(list_.begin() + start_[n], list_.end(), static_cast<std::uint32_t>(n));
    listsBuilt_ = true;
}

std::size_t NeighborSearch::memoryBytes() const {
    std::size_t bytes = (start_.capacity() + list_.capacity()) * sizeof(std::uint32_t);
    for (const auto& m : masks_) bytes += m.capacity();
    return bytes + (kind_ == GridKind::Hash ? hash_.memoryBytes() : sorted_.memoryBytes());
}

}  // namespace sph
