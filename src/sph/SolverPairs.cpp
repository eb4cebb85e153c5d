// The pair sums of a step (paper section 4.1): density and pressure, then the pressure and
// viscosity accelerations, with the boundary planes' share. Two paths compute the same sums:
// the reference one over the hash grid's neighbour lists, and the fast one over the sorted
// grid's contiguous candidate ranges, eight candidates at a time (Simd.h).
#include <algorithm>
#include <cmath>

#include "HashGrid.h"
#include "Simd.h"
#include "Solver.h"
#include "SortedGrid.h"

namespace sph {

namespace {

// A unit direction for a pair of coincident particles (r = 0), where the kernel gradient has
// none. It depends only on the pair's identities and flips sign when the pair is swapped, so the
// pair is pushed apart symmetrically and the result is reproducible.
glm::vec3 pairDirection(std::uint32_t a, std::uint32_t b) {
    const std::uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
    std::uint32_t x = lo * 0x9E3779B1u ^ (hi + 0x7F4A7C15u) * 0x85EBCA77u;
    auto next = [&x]() {
        x ^= x << 13; x ^= x >> 17; x ^= x << 5;
        return static_cast<float>(x & 0xFFFFFF) / static_cast<float>(0xFFFFFF) * 2.0f - 1.0f;
    };
    glm::vec3 d(next(), next(), next());
    const float len = glm::length(d);
    d = len > 1e-3f ? d / len : glm::vec3(0.0f, 1.0f, 0.0f);
    return a < b ? d : -d;
}

}  // namespace

void Solver::gatherPairData() {
    // Flat float copies of what the pair loops read, in the grid's order: contiguous x, y, z
    // (and velocity) let the sorted grid's loops run as SIMD over index ranges. The effective
    // mass is 0 for obstacle particles when obstacles are switched off, which removes them from
    // density and forces without a branch in the loops.
    const std::size_t n = particles_.size();
    // Padding past the end: far away and massless, so vector loads there contribute nothing.
    for (auto* a : {&px_, &py_, &pz_, &vx_, &vy_, &vz_, &meff_, &vol_, &pterm_, &pweight_}) a->resize(n + simd::kLanes);
    for (std::size_t k = n; k < n + simd::kLanes; ++k) {
        px_[k] = py_[k] = pz_[k] = 1e18f;  // squared, still finite in float
        vx_[k] = vy_[k] = vz_[k] = meff_[k] = vol_[k] = pterm_[k] = pweight_[k] = 0.0f;
    }
    const bool obstacles = params_.useObstacles != 0;
    const auto& x = particles_.position;
    const auto& v = particles_.velocity;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        px_[i] = x[i].x; py_[i] = x[i].y; pz_[i] = x[i].z;
        vx_[i] = v[i].x; vy_[i] = v[i].y; vz_[i] = v[i].z;
        meff_[i] = (obstacles || !particles_.kind[i]) ? particles_.mass[i] : 0.0f;
    }
}

void Solver::finishDensity(std::size_t i, float sum, float count) {
    // rho_i = sum_j m_j W_poly6(r_ij) (paper 4.1), the particle itself included; clamped at rho0
    // so that no particle has a negative pressure.
    // Planes: the half-space beyond each plane mirrors the particle's fluid (WallIntegrals.h).
    // Near an edge or corner the half-spaces beyond the planes overlap: adding their fractions
    // counts the overlap twice and overestimates the density (by 14 % on an edge and 47 % in a
    // corner at h = 2 spacings, which blows up a stiff Tait fluid). The fraction left inside is
    // the product of the fractions inside each plane (exact for orthogonal planes and a kernel
    // separable in the planes' normals, close for Poly6: 5.7 % and 7.2 % there, single-plane 3.3 %).
    float inside = 1.0f;
    for (const Plane& p : planes_) inside *= 1.0f - walls_.density(p.signedDistance(particles_.position[i]));
    const float beyond = 1.0f - std::max(inside, 0.125f);
    const float rho = std::max(kernels_.poly6Coef * sum / (1.0f - beyond), eos_.rho0);
    particles_.density[i] = rho;
    particles_.pressure[i] = eos_.pressure(rho);
    vol_[i] = meff_[i] / rho;
    if (params_.pressureForm() == PressureForce::Symmetric) {
        pterm_[i] = particles_.pressure[i] / (rho * rho);
        pweight_[i] = meff_[i];
    } else {
        pterm_[i] = particles_.pressure[i];
        pweight_[i] = vol_[i];
    }
    neighborCount_[i] = count;
}

template <class Grid>
void Solver::densityPass(const Grid& grid) {
    // Reference path (hash grid): one neighbour at a time from the grid's lists.
    const std::size_t n = particles_.size();
    const glm::vec3* x = particles_.position.data();
    const float h2 = kernels_.h2;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (!params_.useObstacles && particles_.kind[i]) { finishDensity(i, 0.0f, 0.0f); continue; }
        float sum = meff_[i] * h2 * h2 * h2, count = 0.0f;  // the particle itself, r = 0
        grid.forEachNeighbor(static_cast<std::uint32_t>(i), x, [&](std::uint32_t j, const glm::vec3&, float r2) {
            const float d = h2 - r2;
            sum += meff_[j] * d * d * d;
            count += meff_[j] > 0.0f ? 1.0f : 0.0f;
        });
        finishDensity(i, sum, count);
    }
}

namespace {

// The inner loops of the fast path, over one contiguous candidate range [b, e). They are
// functions of their own with local accumulators so that the compiler keeps the sums in
// vector registers (accumulating into captured references defeats the vectoriser).
struct PairArrays {
    const float *x, *y, *z, *vx, *vy, *vz, *mass, *volume, *pterm, *pweight;
};

// Per-lane sums, carried across a particle's ranges and added across lanes once at the end.
struct DensitySums { simd::vf sum = simd::splat(0.0f), count = simd::splat(0.0f); };

// The arrays are padded with kLanes entries past the last particle (far away, massless), so a
// vector load at the end of a range never reads outside them; lanes past the range are masked.
inline void densityRange(const PairArrays& a, simd::vf x, simd::vf y, simd::vf z, simd::vf H2, std::size_t b,
                         std::size_t e, DensitySums& acc) {
    using namespace simd;
    const vf zero = splat(0.0f), one = splat(1.0f);
    for (std::size_t j = b; j < e; j += kLanes) {
        const vf dx = x - load(a.x + j), dy = y - load(a.y + j), dz = z - load(a.z + j);
        const vf d = H2 - (dx * dx + dy * dy + dz * dz);
        const vi inside = (d > zero) & firstLanes(static_cast<std::ptrdiff_t>(e - j));
        if (!simd::any(inside)) continue;  // most chunks hold no neighbour (see forceRange)
        const vf m = load(a.mass + j);
        const vf dm = select(inside, d, zero);
        acc.sum += m * dm * dm * dm;
        acc.count += select(inside & (m > zero), one, zero);
    }
}

struct ForceSums8 {
    simd::vf px = simd::splat(0.0f), py = px, pz = px, qx = px, qy = px, qz = px, coincident = px;
};

struct ParticleI { simd::vf x, y, z, vx, vy, vz, P; };

inline void forceRange(const PairArrays& a, const ParticleI& p, simd::vf H, simd::vf H2, simd::vf E2,
                       std::size_t b, std::size_t e, ForceSums8& acc) {
    using namespace simd;
    const vf zero = splat(0.0f), one = splat(1.0f);
    for (std::size_t j = b; j < e; j += kLanes) {
        const vf dx = p.x - load(a.x + j), dy = p.y - load(a.y + j), dz = p.z - load(a.z + j);
        const vf r2 = dx * dx + dy * dy + dz * dz;
        const vi inside = (r2 < H2) & firstLanes(static_cast<std::ptrdiff_t>(e - j));
        // Two thirds of the 8-candidate chunks of a row hold no neighbour at all (the sphere
        // fills 15 % of the 27 cells): skipping them beats the occasional mispredicted branch.
        if (!simd::any(inside)) continue;
        const vi apart = inside & (r2 > E2);  // excludes the particle itself and coincident ones
        const vf r = simd::sqrt(select(apart, r2, one));
        const vf hr = select(inside, H - r, zero);
        const vf V = load(a.volume + j);
        const vf sp = select(apart, (p.P + load(a.pterm + j)) * load(a.pweight + j) * hr * hr / r, zero);
        acc.px += sp * dx; acc.py += sp * dy; acc.pz += sp * dz;
        // Coincident neighbours (r = 0) still feel viscosity: (h - 0) weights their velocity.
        const vf sv = V * select(inside & ~apart, H, hr);
        acc.qx += sv * (load(a.vx + j) - p.vx);
        acc.qy += sv * (load(a.vy + j) - p.vy);
        acc.qz += sv * (load(a.vz + j) - p.vz);
        acc.coincident += select(inside & ~apart, one, zero);
    }
}

}  // namespace

void Solver::densityPassSorted(const SortedGrid& grid) {
    // Fast path: the same sum over contiguous candidate ranges, branch-free so it vectorises.
    // The candidate itself is in its own range (r = 0 gives the self term).
    const std::size_t n = particles_.size();
    const simd::vf H2 = simd::splat(kernels_.h2);
    const PairArrays a{px_.data(), py_.data(), pz_.data(), vx_.data(), vy_.data(), vz_.data(),
                       meff_.data(), vol_.data(), pterm_.data(), pweight_.data()};
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        const simd::vf x = simd::splat(a.x[i]), y = simd::splat(a.y[i]), z = simd::splat(a.z[i]);
        DensitySums acc;
        grid.forEachRange(particles_.position[i],
                          [&](std::uint32_t b, std::uint32_t e) { densityRange(a, x, y, z, H2, b, e, acc); });
        finishDensity(i, simd::sum(acc.sum), simd::sum(acc.count) - (meff_[i] > 0.0f ? 1.0f : 0.0f));
    }
}

// The pair terms of section 4.1, shared by both paths. With V_j = m_j / rho_j:
//   pressure:  a_i -= sum_j m_j (P_i + P_j) / (2 rho_i rho_j) grad W_spiky(r_ij)
//            = -spikyCoef / (2 rho_i) sum_j (P_i + P_j) V_j (h - r)^2 r_ij / r
//   or, with pressure_force = symmetric (standard SPH),
//   pressure:  a_i -= sum_j m_j (P_i / rho_i^2 + P_j / rho_j^2) grad W_spiky(r_ij)
//   viscosity: a_i += nu sum_j V_j (v_j - v_i) lap W_visc(r_ij) = nu viscLapCoef sum_j V_j (h - r)(v_j - v_i)
// (The paper writes m_j / m_i and omits the 1/rho_i of the pressure term; with its m = 1 the
// forms agree. Its epsilon is a kinematic viscosity, as here.) The paper's average
// (P_i + P_j) / 2 makes the sum approximate grad P / (2 rho): a fluid at rest carries twice its
// hydrostatic pressure. The symmetric form approximates grad P / rho and is what the water
// preset uses.
struct Solver::ForceSums {
    glm::vec3 pressure{0.0f};   // sum (pterm_i + pterm_j) pweight_j (h - r)^2 r_ij / r
    glm::vec3 viscosity{0.0f};  // sum V_j (h - r) (v_j - v_i)
};

glm::vec3 Solver::finishAcceleration(std::size_t i, const ForceSums& f) const {
    const Kernels& K = kernels_;
    const glm::vec3 g(params_.gravityX, params_.gravityY, params_.gravityZ);
    const float rhoi = particles_.density[i];
    const bool symmetric = params_.pressureForm() == PressureForce::Symmetric;
    // The symmetric form is corrected to a consistent gradient on the scene's lattice
    // (Solver::gradientCorrection_); the paper's form is kept as the paper wrote it.
    glm::vec3 a = g - (symmetric ? K.spikyGradCoef * gradientCorrection_ : K.spikyGradCoef / (2.0f * rhoi)) * f.pressure;
    const float Pi = particles_.pressure[i];
    if (params_.useViscosity) a += static_cast<float>(params_.viscosity) * K.viscLapCoef * f.viscosity;
    // Planes: the push of the mirrored fluid beyond them and its viscosity (WallIntegrals.h).
    const glm::vec3 vi = particles_.velocity[i];
    const float nu = params_.useViscosity ? static_cast<float>(params_.viscosity) : 0.0f;
    for (const Plane& p : planes_) {
        const float d = p.signedDistance(particles_.position[i]);
        if (d >= K.h) continue;
        // The mirrored pair: (P_i + P_i) / (2 rho_i) per volume for the paper's form, 2 P_i / rho_i
        // for the symmetric one.
        float push = Pi > 0.0f ? (symmetric ? 2.0f : 1.0f) * Pi / rhoi * walls_.gradient(d) : 0.0f;
        push -= 2.0f * nu * glm::dot(vi, p.normal) * walls_.laplacian(d);
        a += push * p.normal;
    }
    if (params_.useBoundaryRepulsion && repulsionAtContact_ > 0.0f) {
        // The paper's extra repulsion (section 4.4): grows quadratically from 0 at distance d0 to A at contact.
        const float d0 = repulsionRange_, A = repulsionAtContact_;
        for (const Plane& p : planes_) {
            const float d = p.signedDistance(particles_.position[i]);
            if (d < d0) {
                const float q = 1.0f - std::max(d, 0.0f) / d0;
                a += (A * q * q) * p.normal;
            }
        }
    }
    return a;
}

template <class Grid>
void Solver::forcePass(const Grid& grid) {
    // Reference path (hash grid).
    const std::size_t n = particles_.size();
    const glm::vec3* x = particles_.position.data();
    const glm::vec3* v = particles_.velocity.data();
    const float* P = pterm_.data();
    const float* W = pweight_.data();
    const float* V = vol_.data();
    const std::uint32_t* id = particles_.id.data();
    const float h = kernels_.h, eps = 1e-6f * h;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (particles_.kind[i]) { particles_.acceleration[i] = glm::vec3(0.0f); continue; }
        ForceSums f;
        const float Pi = P[i];
        grid.forEachNeighbor(static_cast<std::uint32_t>(i), x, [&](std::uint32_t j, const glm::vec3& rij, float r2) {
            const float r = std::sqrt(r2), hr = h - r;
            // Coincident particles have no direction: a fixed one per pair pushes them apart.
            const glm::vec3 dir = r > eps ? rij * (1.0f / r) : pairDirection(id[i], id[j]);
            f.pressure += ((Pi + P[j]) * W[j] * hr * hr) * dir;
            f.viscosity += (V[j] * hr) * (v[j] - v[i]);
        });
        particles_.acceleration[i] = finishAcceleration(i, f);
    }
}

void Solver::forcePassSorted(const SortedGrid& grid) {
    // Fast path: branch-free sums over candidate ranges. The particle itself and coincident
    // neighbours (r below eps) are masked out of the pressure sum; if a particle has coincident
    // neighbours, a scalar pass adds their push along a fixed per-pair direction.
    const std::size_t n = particles_.size();
    const float h = kernels_.h, eps = 1e-6f * h, eps2 = eps * eps;
    const simd::vf H = simd::splat(h), H2 = simd::splat(kernels_.h2), E2 = simd::splat(eps2);
    const PairArrays a{px_.data(), py_.data(), pz_.data(), vx_.data(), vy_.data(), vz_.data(),
                       meff_.data(), vol_.data(), pterm_.data(), pweight_.data()};
    const std::uint32_t* id = particles_.id.data();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (particles_.kind[i]) { particles_.acceleration[i] = glm::vec3(0.0f); continue; }
        using simd::splat;
        const ParticleI p{splat(a.x[i]), splat(a.y[i]), splat(a.z[i]), splat(a.vx[i]), splat(a.vy[i]),
                          splat(a.vz[i]), splat(a.pterm[i])};
        ForceSums8 acc;
        grid.forEachRange(particles_.position[i],
                          [&](std::uint32_t b, std::uint32_t e) { forceRange(a, p, H, H2, E2, b, e, acc); });
        ForceSums f;
        f.pressure = {simd::sum(acc.px), simd::sum(acc.py), simd::sum(acc.pz)};
        f.viscosity = {simd::sum(acc.qx), simd::sum(acc.qy), simd::sum(acc.qz)};
        if (simd::sum(acc.coincident) > 1.0f) {  // more than the particle itself
            const glm::vec3* x = particles_.position.data();
            const float Pi = a.pterm[i];
            grid.forEachNeighbor(static_cast<std::uint32_t>(i), x, [&](std::uint32_t j, const glm::vec3&, float r2) {
                if (r2 > eps2) return;
                f.pressure += ((Pi + a.pterm[j]) * a.pweight[j] * h * h) * pairDirection(id[i], id[j]);
            });
        }
        particles_.acceleration[i] = finishAcceleration(i, f);
    }
}

void Solver::computeDensityPressure() {
    eos_ = Eos(params_);
    gatherPairData();
    if (params_.gridKind() == GridKind::Hash) densityPass(*hashGrid_);
    else densityPassSorted(*sortedGrid_);
}

void Solver::computeForces() {
    repulsionRange_ = static_cast<float>(params_.boundaryDistance > 0 ? params_.boundaryDistance : 0.5 * kernels_.h);
    repulsionAtContact_ = static_cast<float>(params_.boundaryRepulsion);
    if (params_.gridKind() == GridKind::Hash) forcePass(*hashGrid_);
    else forcePassSorted(*sortedGrid_);
}

}  // namespace sph
