#include "Neighbors.h"

#include <algorithm>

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
    struct NoSums {
        void group(std::uint32_t, simd::vf, simd::vf, simd::vf, simd::vf, simd::vi) {}
        void finish() {}
    };
    buildLists(xs, ys, zs, n, [](std::size_t) { return NoSums{}; });
}

void NeighborSearch::reserveBlocks(std::size_t n, std::size_t blocks) {
    // Room for the last step's count and a sixteenth more, so that a flow that gathers rarely
    // needs the second pass; at the first build, for 32 neighbours a particle (26 on the
    // scenes' lattices, h = 2 spacings). Storage grows by a sixteenth more than it needs, so
    // that it is seldom moved (new memory costs its page faults: 30 ms for 14 MB here).
    blockBegin_.resize(blocks + 1);
    blockBegin_[0] = 0;
    std::size_t needs = 0;
    for (std::size_t t = 0; t < blocks; ++t) {
        const std::size_t need = blockNeed_[t] ? blockNeed_[t] : 32 * (n * (t + 1) / blocks - n * t / blocks);
        blockBegin_[t + 1] = blockBegin_[t] + need + need / 16 + 1024 + HashGrid::kListPadding;
        needs += need;
    }
    checkListEntries(needs, n);
    const std::size_t size = blockBegin_[blocks] + HashGrid::kListPadding;
    if (size > list_.capacity()) list_.reserve(size + size / 16);
    list_.resize(size);
}

void NeighborSearch::padBlocks(std::size_t n) {
    const std::size_t blocks = blockUsed_.size();
    for (std::size_t t = 0; t < blocks; ++t) {
        const auto b = list_.begin() + static_cast<std::ptrdiff_t>(blockBegin_[t] + blockUsed_[t]);
        std::fill(b, b + HashGrid::kListPadding, static_cast<std::uint32_t>(n));
    }
    std::fill(list_.begin() + static_cast<std::ptrdiff_t>(blockBegin_[blocks]), list_.end(), static_cast<std::uint32_t>(n));
}

std::size_t NeighborSearch::memoryBytes() const {
    const std::size_t bytes = (start_.capacity() + count_.capacity() + list_.capacity()) * sizeof(std::uint32_t);
    return bytes + (kind_ == GridKind::Hash ? hash_.memoryBytes() : sorted_.memoryBytes());
}

}  // namespace sph
