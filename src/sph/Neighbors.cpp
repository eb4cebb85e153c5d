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

void NeighborSearch::finishBuild(const std::vector<glm::vec3>& position, bool withLists) {
    if (kind_ == GridKind::Hash || !withLists) return;
    // Lists from the sorted grid's ranges in one pass: each thread takes a contiguous block of
    // particles in index order and appends their lists to a buffer of its own; the buffers are
    // then copied end to end. Every particle's list is the same for any thread count, and the
    // candidates are tested once (a count pass and a fill pass cost twice the distance tests:
    // 18 % of a DFSPH step on the water dam break).
    const std::size_t n = position.size();
    const float h2 = h_ * h_;
    const glm::vec3* pos = position.data();
    count_.resize(n);
    start_.resize(n + 1);
    const int threads = std::max(1, omp_get_max_threads());
    if (buffers_.size() < static_cast<std::size_t>(threads)) buffers_.resize(threads);
#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num(), nt = omp_get_num_threads();
        const std::size_t b = n * t / nt, e = n * (t + 1) / nt;
        std::vector<std::uint32_t>& out = buffers_[t];
        out.clear();
        for (std::size_t i = b; i < e; ++i) {
            const std::size_t before = out.size();
            const glm::vec3 xi = pos[i];
            sorted_.forEachRange(xi, [&](std::uint32_t rb, std::uint32_t re) {
                for (std::uint32_t j = rb; j < re; ++j) {
                    const glm::vec3 d = xi - pos[j];
                    if (glm::dot(d, d) < h2 && j != i) out.push_back(j);
                }
            });
            count_[i] = static_cast<std::uint32_t>(out.size() - before);
        }
#pragma omp barrier
#pragma omp single
        {
            start_[0] = 0;
            for (std::size_t i = 0; i < n; ++i) start_[i + 1] = start_[i] + count_[i];
            list_.resize(start_[n] + HashGrid::kListPadding);
            for (std::size_t k = start_[n]; k < list_.size(); ++k) list_[k] = static_cast<std::uint32_t>(n);
        }
        if (!out.empty()) std::copy(out.begin(), out.end(), list_.begin() + start_[b]);
    }
    listsBuilt_ = true;
}

std::size_t NeighborSearch::memoryBytes() const {
    std::size_t bytes = (start_.capacity() + list_.capacity() + count_.capacity()) * sizeof(std::uint32_t);
    for (const auto& b : buffers_) bytes += b.capacity() * sizeof(std::uint32_t);
    return bytes + (kind_ == GridKind::Hash ? hash_.memoryBytes() : sorted_.memoryBytes());
}

}  // namespace sph
