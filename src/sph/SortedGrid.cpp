#include "SortedGrid.h"

#include <algorithm>
#include <limits>

namespace sph {

void SortedGrid::build(const std::vector<glm::vec3>& position, float h) {
    const std::size_t n = position.size();
    inv_ = static_cast<float>(kReach) / h;
    h2_ = h * h;
    invMax_ = inv_ * static_cast<float>(kMaxSub);

    // Bounding box of the particles in cell coordinates (along x in the finest sub-cells).
    int lo0 = std::numeric_limits<int>::max(), lo1 = lo0, lo2 = lo0;
    int hi0 = std::numeric_limits<int>::min(), hi1 = hi0, hi2 = hi0;
#pragma omp parallel for schedule(static) reduction(min : lo0, lo1, lo2) reduction(max : hi0, hi1, hi2)
    for (std::size_t p = 0; p < n; ++p) {
        const int cx = cellIndex(position[p].x, invMax_), cy = cellIndex(position[p].y, inv_), cz = cellIndex(position[p].z, inv_);
        lo0 = std::min(lo0, cx); lo1 = std::min(lo1, cy); lo2 = std::min(lo2, cz);
        hi0 = std::max(hi0, cx); hi1 = std::max(hi1, cy); hi2 = std::max(hi2, cz);
    }
    if (n == 0) lo0 = hi0 = lo1 = hi1 = lo2 = hi2 = 0;
    // Dense keys while the box has at most 4 keys per particle (bounded memory), with as many
    // sub-cells as that allows; else hashed cells.
    const double limit = 4.0 * static_cast<double>(n) + 4096.0;
    const double plane = (static_cast<double>(hi1) - lo1 + 1) * (static_cast<double>(hi2) - lo2 + 1);
    dense_ = false;
    for (int shift = 0; (kMaxSub >> shift) >= 1 && !dense_; ++shift) {
        const int xlo = lo0 >> shift, xhi = hi0 >> shift;  // arithmetic shift: floor division
        if ((static_cast<double>(xhi) - xlo + 1) * plane <= limit) {
            dense_ = true;
            shift_ = shift;
            lo_[0] = xlo;
            dim_[0] = xhi - xlo + 1;
        }
    }
    std::size_t keys;
    if (dense_) {
        lo_[1] = lo1; dim_[1] = hi1 - lo1 + 1;
        lo_[2] = lo2; dim_[2] = hi2 - lo2 + 1;
        keys = static_cast<std::size_t>(dim_[0]) * dim_[1] * dim_[2];
    } else {
        keys = 1;
        while (keys < 2 * n) keys <<= 1;
        hashMask_ = static_cast<std::uint32_t>(keys - 1);
    }

    key_.resize(n);
#pragma omp parallel for schedule(static)
    for (std::size_t p = 0; p < n; ++p) {
        const int cj = cellIndex(position[p].y, inv_);
        const int ck = cellIndex(position[p].z, inv_);
        key_[p] = dense_ ? static_cast<std::uint32_t>(
                               (static_cast<std::size_t>(ck - lo_[2]) * dim_[1] + (cj - lo_[1])) * dim_[0] +
                               (subcellIndex(position[p].x) - lo_[0]))
                         : hashKey(cellIndex(position[p].x, inv_), cj, ck);
    }

    // Counting sort (stable, so the result is independent of threads and of history). A
    // parallel one (a histogram per thread) measured no faster on the paper preset. The counts
    // become each cell's first index, the scatter advances them to the next cell's, and a shift
    // by one slot makes them the starts again (no array of cursors).
    cellStart_.assign(keys + 1, 0);
    for (std::size_t p = 0; p < n; ++p) ++cellStart_[key_[p]];
    std::uint32_t sum = 0;
    for (std::size_t c = 0; c < keys; ++c) {
        const std::uint32_t count = cellStart_[c];
        cellStart_[c] = sum;
        sum += count;
    }
    order_.resize(n);
    for (std::size_t p = 0; p < n; ++p) order_[cellStart_[key_[p]]++] = static_cast<std::uint32_t>(p);
    std::copy_backward(cellStart_.begin(), cellStart_.end() - 1, cellStart_.end());
    cellStart_[0] = 0;
}

std::size_t SortedGrid::memoryBytes() const {
    return (key_.capacity() + order_.capacity() + cellStart_.capacity()) *
           sizeof(std::uint32_t);
}

}  // namespace sph
