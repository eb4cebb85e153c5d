#include "Neighbors.h"

#include "Simd.h"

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
    // Lists from the sorted grid's ranges, in two passes (count, then fill) so that each
    // particle's list is written by one thread in a fixed order: thread-count independent.
    const std::size_t n = position.size();
    const float h2 = h_ * h_;
    const glm::vec3* pos = position.data();
    count_.resize(n);
    auto visit = [&](std::size_t i, auto&& emit) {
        const glm::vec3 xi = pos[i];
        sorted_.forEachRange(xi, [&](std::uint32_t b, std::uint32_t e) {
            for (std::uint32_t j = b; j < e; ++j) {
                const glm::vec3 d = xi - pos[j];
                if (glm::dot(d, d) < h2 && j != i) emit(j);
            }
        });
    };
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t c = 0;
        visit(i, [&](std::uint32_t) { ++c; });
        count_[i] = c;
    }
    start_.resize(n + 1);
    start_[0] = 0;
    for (std::size_t i = 0; i < n; ++i) start_[i + 1] = start_[i] + count_[i];
    list_.resize(start_[n] + HashGrid::kListPadding);
    for (std::size_t k = start_[n]; k < list_.size(); ++k) list_[k] = static_cast<std::uint32_t>(n);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t* out = list_.data() + start_[i];
        visit(i, [&](std::uint32_t j) { *out++ = j; });
    }
    listsBuilt_ = true;
}

std::size_t NeighborSearch::memoryBytes() const {
    std::size_t bytes = (start_.capacity() + list_.capacity() + count_.capacity()) * sizeof(std::uint32_t);
    return bytes + (kind_ == GridKind::Hash ? hash_.memoryBytes() : sorted_.memoryBytes());
}

}  // namespace sph
