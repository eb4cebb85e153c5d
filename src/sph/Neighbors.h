// The neighbour search of a step, as one abstraction over both grids: for particle i it yields
// "spans" of candidate indices that hold every neighbour within h. The pair sums of every
// pressure solver are written once, over spans (Spans.h), and do not know which grid fed them.
//
//   sorted grid   RangeSpan: 9 contiguous index ranges (rows of 3 cells), the particle itself
//                 included; candidates further than h are masked out by the sums.
//   hash grid     ListSpan: the paper's per-particle neighbour list (pairs closer than h, the
//                 particle itself excluded).
//   lists         ListSpan over per-step neighbour lists built once from the sorted grid, for
//                 solvers that run their pair sums many times a step (DFSPH's iterations):
//                 about 4 bytes a pair, against ~6 candidates tested per neighbour on ranges.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "HashGrid.h"
#include "Params.h"
#include "SortedGrid.h"

namespace sph {

// Candidates begin..end-1, contiguous in the (cell-sorted) particle arrays.
struct RangeSpan {
    std::uint32_t begin, end;
    std::uint32_t size() const { return end - begin; }
};
// Candidates index[0..count-1]. The list is padded past its end with valid indices of a
// far-away, massless padding particle, so a vector load of a whole lane group is always safe.
struct ListSpan {
    const std::uint32_t* index;
    std::uint32_t count;
    std::uint32_t first;  // the position of index[0] in the step's lists (for data kept per pair)
    std::uint32_t size() const { return count; }
};

class NeighborSearch {
public:
    // Rebuilds the grid for the positions. For the sorted grid it returns the order that sorts
    // the particles by cell (the caller permutes every per-particle array by it, then calls
    // finishBuild); for the hash grid the order is empty.
    const std::vector<std::uint32_t>* build(GridKind kind, const std::vector<glm::vec3>& position, float h);
    // After the permutation: builds the per-step neighbour lists when asked (withLists), from
    // the sorted positions of the n particles as flat arrays padded with simd::kLanes far-away
    // entries (SimData's pair arrays). The hash grid always has lists. Lists are padded with
    // the index n (the padding particle).
    void finishBuild(const float* x, const float* y, const float* z, std::size_t n, bool withLists);

    // Whether spans include the particle itself (ranges do, lists do not).
    bool spansIncludeSelf() const { return !hasLists(); }
    bool hasLists() const { return kind_ == GridKind::Hash || listsBuilt_; }

    // Calls f(span) for the candidate spans of particle i at position x.
    template <class F>
    void forEachSpan(std::uint32_t i, const glm::vec3& x, F&& f) const {
        if (hasLists()) {
            const ListSpan s = listSpan(i);
            if (s.count) f(s);
        } else {
            sorted_.forEachRange(x, [&](std::uint32_t b, std::uint32_t e) { f(RangeSpan{b, e}); });
        }
    }
    // Particle i's neighbour list; empty when this step has no lists.
    ListSpan listSpan(std::uint32_t i) const {
        if (kind_ == GridKind::Hash) {
            const std::uint32_t b = hash_.listStart(i);
            return {hash_.listData() + b, hash_.listStart(i + 1) - b, b};
        }
        if (!listsBuilt_) return {list_.data(), 0, 0};
        return {list_.data() + start_[i], start_[i + 1] - start_[i], start_[i]};
    }
    // Scalar access, one neighbour at a time (j != i, |x_i - x_j| < h): f(j, x_i - x_j, r^2).
    template <class F>
    void forEachNeighbor(std::uint32_t i, const glm::vec3* pos, F&& f) const {
        if (kind_ == GridKind::Hash) hash_.forEachNeighbor(i, pos, f);
        else sorted_.forEachNeighbor(i, pos, f);
    }
    // Neighbours of an arbitrary point (probes, obstacle forces): f(j, x - x_j, r^2) for every
    // particle within h of x, using the grid of the last build.
    template <class F>
    void forEachNear(const glm::vec3& x, const glm::vec3* pos, F&& f) const {
        const float h2 = h_ * h_;
        if (kind_ == GridKind::Hash) {
            hash_.forEachNear(x, pos, f);
            return;
        }
        sorted_.forEachRange(x, [&](std::uint32_t b, std::uint32_t e) {
            for (std::uint32_t j = b; j < e; ++j) {
                const glm::vec3 d = x - pos[j];
                const float r2 = glm::dot(d, d);
                if (r2 < h2) f(j, d, r2);
            }
        });
    }

    GridKind kind() const { return kind_; }
    const SortedGrid& sortedGrid() const { return sorted_; }
    const HashGrid& hashGrid() const { return hash_; }
    std::size_t memoryBytes() const;
    // The pairs in this step's lists (their padding past the end not counted).
    std::size_t listEntries() const {
        return kind_ == GridKind::Hash ? hash_.neighborCount() : (listsBuilt_ ? list_.size() - HashGrid::kListPadding : 0);
    }

private:
    GridKind kind_ = GridKind::Sorted;
    float h_ = 1.0f;
    HashGrid hash_;
    SortedGrid sorted_;
    bool listsBuilt_ = false;
    std::vector<std::uint32_t> start_, list_;  // CSR lists of the sorted grid, padded
    std::vector<std::vector<std::uint8_t>> masks_;  // per thread, while building lists (finishBuild)
};

}  // namespace sph
