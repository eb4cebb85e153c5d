#include "NeighborCount.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sph::render {

void countNeighbors(const std::vector<glm::vec3>& x, float radius, std::vector<std::uint8_t>& out) {
    const std::size_t n = x.size();
    out.assign(n, 0);
    if (n == 0 || !(radius > 0.0f)) return;
    auto finite = [](const glm::vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); };
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const glm::vec3& p : x)
        if (finite(p)) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    if (lo.x > hi.x) return;
    // Cells at least radius wide; coarser when the points are far-flung, so the grid stays
    // within a few cells per point.
    float cell = radius;
    glm::ivec3 dims;
    const double maxCells = std::max<double>(1 << 16, 4.0 * static_cast<double>(n));
    for (;;) {
        const glm::vec3 d = glm::floor((hi - lo) / cell) + 1.0f;
        if (static_cast<double>(d.x) * d.y * d.z <= maxCells) {
            dims = glm::ivec3(d);
            break;
        }
        cell *= 2.0f;
    }
    auto cellOf = [&](const glm::vec3& p) {
        return glm::clamp(glm::ivec3(glm::floor((p - lo) / cell)), glm::ivec3(0), dims - 1);
    };
    auto index = [&](const glm::ivec3& c) {
        return (static_cast<std::size_t>(c.z) * dims.y + c.y) * dims.x + c.x;
    };
    const std::size_t cells = static_cast<std::size_t>(dims.x) * dims.y * dims.z;
    std::vector<std::uint32_t> start(cells + 1, 0), order(n);
    std::vector<std::uint32_t> home(n, std::numeric_limits<std::uint32_t>::max());
    for (std::size_t i = 0; i < n; ++i)
        if (finite(x[i])) {
            home[i] = static_cast<std::uint32_t>(index(cellOf(x[i])));
            ++start[home[i] + 1];
        }
    for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
        if (home[i] != std::numeric_limits<std::uint32_t>::max()) order[fill[home[i]]++] = static_cast<std::uint32_t>(i);

    const float r2 = radius * radius;
    for (std::size_t i = 0; i < n; ++i) {
        if (home[i] == std::numeric_limits<std::uint32_t>::max()) continue;
        const glm::ivec3 c = cellOf(x[i]);
        const glm::ivec3 a = glm::max(c - 1, glm::ivec3(0)), b = glm::min(c + 1, dims - 1);
        unsigned count = 0;
        for (int z = a.z; z <= b.z; ++z)
            for (int y = a.y; y <= b.y; ++y)
                for (int xc = a.x; xc <= b.x; ++xc) {
                    const std::size_t k = index({xc, y, z});
                    for (std::uint32_t m = start[k]; m < start[k + 1]; ++m) {
                        const std::uint32_t j = order[m];
                        const glm::vec3 d = x[i] - x[j];
                        count += j != i && glm::dot(d, d) < r2;
                    }
                }
        out[i] = static_cast<std::uint8_t>(std::min(count, 255u));
    }
}

}  // namespace sph::render
