#include "Solver.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "Eos.h"
#include "HashGrid.h"
#include "Simd.h"
#include "SortedGrid.h"

namespace sph {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Most particles a scene may create: beyond this the memory (about 100 bytes a particle plus
// the grid) is more than a desktop has, and a typo such as count = 1e12 must not try.
constexpr long long kMaxParticles = 50'000'000;

// Sum of W_poly6 over an infinite lattice with spacings s, seen from one lattice point (itself
// included). A particle of mass m in that packing has density m * sum, so m = rho0 / sum gives
// the initial packing exactly the rest density.
double latticeKernelSum(const Kernels& k, const glm::dvec3& s) {
    double sum = 0.0;
    const int nx = static_cast<int>(std::ceil(k.h / s.x)), ny = static_cast<int>(std::ceil(k.h / s.y)),
              nz = static_cast<int>(std::ceil(k.h / s.z));
    for (int a = -nx; a <= nx; ++a)
        for (int b = -ny; b <= ny; ++b)
            for (int c = -nz; c <= nz; ++c) {
                const double r2 = a * a * s.x * s.x + b * b * s.y * s.y + c * c * s.z * s.z;
                sum += k.poly6(static_cast<float>(r2));
            }
    return sum;
}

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

double Solver::DtCriteria::min() const { return std::min({velocity, acceleration, soundSpeed}); }

Solver::DtCriteria Solver::timeStepCriteria(const SolverParams& p, double vmax, double amax, double cmax) {
    // Paper section 4.2, with the minimum instead of the paper's max(...): each criterion is an
    // upper bound for a stable step, so the step must satisfy all three.
    const double h = p.smoothingRadius, C = p.courantFactor;
    const double inf = std::numeric_limits<double>::infinity();
    DtCriteria c;
    c.velocity = C * h / std::max(1.0, vmax);
    c.acceleration = amax > 0.0 ? C * std::sqrt(h / amax) : inf;
    c.soundSpeed = cmax > 0.0 ? C * h / cmax : inf;
    return c;
}

Solver::Solver(const SceneDesc& scene)
    : hashGrid_(std::make_unique<HashGrid>()), sortedGrid_(std::make_unique<SortedGrid>()) {
    if (auto err = validate(scene.params)) throw SceneError(*err);
    params_ = scene.params;
    kernels_.setRadius(static_cast<float>(params_.smoothingRadius));
    walls_.setRadius(kernels_.h);
    planes_ = scene.planes;
    obstacles_ = scene.obstacles;
    buildParticles(scene);
}

Solver::~Solver() = default;

void Solver::buildParticles(const SceneDesc& scene) {
    struct Lattice { glm::vec3 origin; glm::dvec3 step; glm::ivec3 n; long long count; };
    std::vector<Lattice> blocks;
    long long total = 0;
    for (std::size_t b = 0; b < scene.fluids.size(); ++b) {
        const FluidBlock& f = scene.fluids[b];
        const glm::dvec3 size = glm::dvec3(f.max) - glm::dvec3(f.min);
        const std::string where = "fluid block " + std::to_string(b + 1) +
                                  (f.line ? " (line " + std::to_string(f.line) + ")" : std::string());
        if (!(size.x > 0 && size.y > 0 && size.z > 0)) throw SceneError(where + ": max must exceed min on every axis");
        if ((f.count > 0) == (f.spacing > 0)) throw SceneError(where + ": give either count or spacing");
        if (f.count < 0 || f.count > kMaxParticles)
            throw SceneError(where + ": count " + std::to_string(f.count) + " is outside [1, " +
                             std::to_string(kMaxParticles) + "]");
        Lattice L{f.min, {}, {}, 0};
        if (f.count > 0) {
            // Columns on a square-ish lattice across x and z; layers fill up from the bottom,
            // the top layer partly, so the block holds exactly count particles.
            const double s = std::cbrt(size.x * size.y * size.z / static_cast<double>(f.count));
            L.n.x = std::max(1, static_cast<int>(std::lround(size.x / s)));
            L.n.z = std::max(1, static_cast<int>(std::lround(size.z / s)));
            const long long perLayer = static_cast<long long>(L.n.x) * L.n.z;
            L.n.y = static_cast<int>((f.count + perLayer - 1) / perLayer);
            L.step = {size.x / L.n.x, s, size.z / L.n.z};
            L.count = f.count;
        } else {
            const double s = f.spacing;
            const double nx = std::floor(size.x / s), ny = std::floor(size.y / s), nz = std::floor(size.z / s);
            if (nx * ny * nz > static_cast<double>(kMaxParticles))
                throw SceneError(where + ": spacing " + std::to_string(s) + " gives more than " +
                                 std::to_string(kMaxParticles) + " particles");
            L.n = glm::ivec3(std::max(1.0, nx), std::max(1.0, ny), std::max(1.0, nz));
            L.step = {s, s, s};
            L.count = static_cast<long long>(L.n.x) * L.n.y * L.n.z;
        }
        total += L.count;
        if (total > kMaxParticles) throw SceneError("the scene asks for more than " + std::to_string(kMaxParticles) + " particles");
        blocks.push_back(L);
    }
    if (total == 0) throw SceneError("the scene has no fluid particles (add a fluid block)");
    spacing_ = std::cbrt(blocks[0].step.x * blocks[0].step.y * blocks[0].step.z);
    walls_.calibrate(static_cast<float>(spacing_));
    if (kernels_.h < 1.01 * spacing_)
        throw SceneError("smoothing_radius " + std::to_string(kernels_.h) + " is not larger than the particle spacing " +
                         std::to_string(spacing_) + ": particles would have no neighbours");

    const float rho0 = static_cast<float>(params_.restDensity);
    particles_.reserve(static_cast<std::size_t>(total));
    std::uint32_t nextId = 0;
    auto add = [&](const glm::vec3& x, const glm::vec3& v, float m, ParticleKind kind, int obstacle,
                   const glm::vec3& offset) {
        particles_.position.push_back(x);
        particles_.velocity.push_back(v);
        particles_.acceleration.push_back(glm::vec3(0.0f));
        particles_.mass.push_back(m);
        particles_.density.push_back(rho0);
        particles_.pressure.push_back(0.0f);
        particles_.kind.push_back(static_cast<std::uint8_t>(kind));
        particles_.obstacle.push_back(obstacle);
        particles_.localOffset.push_back(offset);
        particles_.id.push_back(nextId++);
    };
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        const Lattice& L = blocks[b];
        const float m = static_cast<float>(rho0 / latticeKernelSum(kernels_, L.step));
        long long placed = 0;
        for (int j = 0; j < L.n.y && placed < L.count; ++j)
            for (int k = 0; k < L.n.z && placed < L.count; ++k)
                for (int i = 0; i < L.n.x && placed < L.count; ++i, ++placed) {
                    const glm::vec3 x = L.origin + glm::vec3((i + 0.5) * L.step.x, (j + 0.5) * L.step.y,
                                                             (k + 0.5) * L.step.z);
                    add(x, scene.fluids[b].velocity, m, ParticleKind::Fluid, -1, glm::vec3(0.0f));
                }
    }
    fluidCount_ = particles_.size();

    // Obstacles: solid boxes of particles on their own lattice (section 4.4).
    for (std::size_t o = 0; o < obstacles_.size(); ++o) {
        const ObstacleDesc& d = obstacles_[o];
        const double s = d.spacing > 0 ? d.spacing : spacing_;
        glm::ivec3 n;
        glm::dvec3 step;
        for (int a = 0; a < 3; ++a) {
            n[a] = std::max(1, static_cast<int>(std::lround(2.0 * d.halfExtents[a] / s)));
            step[a] = 2.0 * d.halfExtents[a] / n[a];
            if (!(d.halfExtents[a] > 0)) throw SceneError("obstacle '" + d.name + "': its box has no size");
        }
        if (static_cast<double>(n.x) * n.y * n.z + static_cast<double>(particles_.size()) > kMaxParticles)
            throw SceneError("obstacle '" + d.name + "' needs too many particles");
        glm::dvec3 latticeStep = step;
        for (int a = 0; a < 3; ++a) if (n[a] == 1) latticeStep[a] = s;  // a one-layer panel
        const float m = static_cast<float>(rho0 / latticeKernelSum(kernels_, latticeStep));
        for (int k = 0; k < n.z; ++k)
            for (int j = 0; j < n.y; ++j)
                for (int i = 0; i < n.x; ++i) {
                    const glm::vec3 off = glm::vec3((i + 0.5) * step.x, (j + 0.5) * step.y, (k + 0.5) * step.z) -
                                          d.halfExtents;
                    add(d.position + off, glm::vec3(0.0f), m, ParticleKind::Obstacle, static_cast<int>(o), off);
                }
    }
    obstaclePoses_.assign(obstacles_.size(), ObstaclePose{});
    neighborCount_.assign(particles_.size(), 0.0f);
    energy_.assign(particles_.size(), 0.0);
    error_.assign(particles_.size(), 0.0);
    placeObstacles(0.0, 0.0);
}

void Solver::setParams(const SolverParams& p) {
    if (auto err = validate(p)) throw SceneError(*err);
    if (p.smoothingRadius < 1.01 * spacing_)
        throw SceneError("parameter 'smoothing_radius' must be larger than the particle spacing " +
                         std::to_string(spacing_));
    // Masses follow h and rho0 so that the scene's packing keeps the rest density.
    if (p.smoothingRadius != params_.smoothingRadius || p.restDensity != params_.restDensity) {
        const glm::dvec3 s(spacing_);
        const double before = latticeKernelSum(kernels_, s);
        Kernels k(static_cast<float>(p.smoothingRadius));
        const double after = latticeKernelSum(k, s);
        const float scale = static_cast<float>((p.restDensity / params_.restDensity) * (before / after));
        for (float& m : particles_.mass) m *= scale;
        kernels_ = k;
        walls_.setRadius(k.h);
        walls_.calibrate(static_cast<float>(spacing_));
    }
    params_ = p;
}

void Solver::setObstacleMotions(const std::vector<ObstacleDesc>& obstacles) {
    if (obstacles.size() != obstacles_.size())
        throw SceneError("the scene now has " + std::to_string(obstacles.size()) + " obstacles instead of " +
                         std::to_string(obstacles_.size()) + ": reset to rebuild it");
    for (std::size_t o = 0; o < obstacles.size(); ++o) {
        obstacles_[o].motion = obstacles[o].motion;
        obstacles_[o].position = obstacles[o].position;
    }
    placeObstacles(time_, 0.0);
}

void Solver::setPlanes(const std::vector<Plane>& planes) { planes_ = planes; }

void Solver::restoreState(const State& s) {
    if (s.particles.size() != particles_.size())
        throw SceneError("the saved state has " + std::to_string(s.particles.size()) + " particles, the scene " +
                         std::to_string(particles_.size()));
    particles_ = s.particles;
    time_ = s.time;
    previousDt_ = s.previousDt;
    placeObstacles(time_, 0.0);
}

void Solver::placeObstacles(double t, double /*dt*/) {
    if (obstacles_.empty()) return;
    for (std::size_t o = 0; o < obstacles_.size(); ++o) {
        const ObstacleDesc& d = obstacles_[o];
        ObstaclePose pose;
        if (d.motion) {
            pose = d.motion(t);
            if (!pose.hasVelocity) {  // central difference of the scene's displacement
                const double eps = 1e-4;
                const ObstaclePose a = d.motion(std::max(0.0, t - eps)), b = d.motion(t + eps);
                pose.velocity = (b.position - a.position) / static_cast<float>(t + eps - std::max(0.0, t - eps));
                pose.hasVelocity = true;
            }
        }
        pose.position += d.position;  // from displacement to centre
        obstaclePoses_[o] = pose;
    }
    const std::size_t n = particles_.size();
    auto& x = particles_.position;
    auto& v = particles_.velocity;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        const int o = particles_.obstacle[i];
        if (o < 0) continue;
        x[i] = obstaclePoses_[o].position + particles_.localOffset[i];
        v[i] = obstaclePoses_[o].velocity;
    }
}

void Solver::findNeighbors() {
    if (params_.gridKind() == GridKind::Hash) {
        hashGrid_->build(particles_.position, kernels_.h);
        return;
    }
    sortedGrid_->build(particles_.position, kernels_.h);
    const auto& order = sortedGrid_->order();
    bool identity = true;
    for (std::size_t k = 0; k < order.size() && identity; ++k) identity = order[k] == k;
    if (!identity) particles_.permute(order);
}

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
    glm::vec3 a = g - (symmetric ? K.spikyGradCoef : K.spikyGradCoef / (2.0f * rhoi)) * f.pressure;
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

void Solver::integrate(double dt) {
    // Leapfrog (kick-drift with the kick centred on the force evaluation): the stored velocity
    // is the half-step velocity v_{n+1/2} = v_{n-1/2} + a_n (dt_{n-1} + dt_n) / 2, and
    // x_{n+1} = x_n + v_{n+1/2} dt_n. It is symplectic (no energy drift for a stable step) and,
    // unlike semi-implicit Euler, exact for a constant acceleration, also when dt varies: a
    // free fall follows g t^2 / 2. The first step kicks by dt_0 / 2 from the initial velocity.
    // Obstacle particles are placed by the scene, not integrated.
    const std::size_t n = particles_.size();
    const float kick = static_cast<float>(0.5 * (previousDt_ + dt));
    const float drift = static_cast<float>(dt);
    auto& x = particles_.position;
    auto& v = particles_.velocity;
    const auto& a = particles_.acceleration;
    const auto& kind = particles_.kind;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (kind[i]) continue;
        v[i] += a[i] * kick;
        x[i] += v[i] * drift;
    }
    previousDt_ = dt;
}

void Solver::applyBoundaries(double /*dt*/) {
    // A particle that crossed a plane is mirrored back inside and its normal velocity reversed
    // and scaled by the restitution (a bounce). Mirroring can push a particle in a corner through
    // a neighbouring plane, so the planes are visited twice and then, as a last resort, the
    // particle is projected onto any plane it is still behind: none ends the step outside.
    //
    // Obstacle boxes are impenetrable in the same way (beyond the paper, whose particle-only
    // obstacles leak when the fluid is soft or pressed hard: a particle squeezes between the
    // obstacle's particles). A fluid particle inside a box leaves through the nearest face with
    // its velocity relative to the obstacle bounced. The particles of the obstacle still give
    // it density and pressure, so the fluid feels it before touching it.
    const std::size_t n = particles_.size();
    const float e = static_cast<float>(params_.restitution);
    const float friction = static_cast<float>(params_.boundaryFriction);
    auto& x = particles_.position;
    auto& v = particles_.velocity;
    const auto& kind = particles_.kind;
    const Plane* planes = planes_.data();
    const std::size_t nPlanes = planes_.size();
    const std::size_t nBoxes = params_.useObstacles ? obstacles_.size() : 0;
    const ObstaclePose* poses = obstaclePoses_.data();
    const ObstacleDesc* boxes = obstacles_.data();
    auto bounce = [&](glm::vec3& vel, const glm::vec3& normal, const glm::vec3& wallVelocity) {
        const glm::vec3 rel = vel - wallVelocity;
        const float vn = glm::dot(rel, normal);
        if (vn >= 0.0f) return;
        const glm::vec3 vt = rel - vn * normal;
        vel = wallVelocity + (1.0f - friction) * vt - e * vn * normal;
    };
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (kind[i]) continue;
        // Planes first: a particle mirrored back inside may land in a box, which then moves
        // it out through a face that is in the domain.
        for (int pass = 0; pass < 2; ++pass)
            for (std::size_t p = 0; p < nPlanes; ++p) {
                const Plane& pl = planes[p];
                const float d = pl.signedDistance(x[i]);
                if (!(d < 0.0f)) continue;
                x[i] -= 2.0f * d * pl.normal;
                bounce(v[i], pl.normal, glm::vec3(0.0f));
            }
        for (std::size_t b = 0; b < nBoxes; ++b) {
            const glm::vec3 q = x[i] - poses[b].position;
            const glm::vec3 he = boxes[b].halfExtents;
            const glm::vec3 depth = he - glm::abs(q);
            // Closed: a particle clamped onto a plane the box stands on (depth 0) is inside too.
            if (!(depth.x >= 0.0f && depth.y >= 0.0f && depth.z >= 0.0f)) continue;
            // Leave through the nearest face whose outside is in the domain: a box standing on
            // the floor must not let particles out through its bottom face, under itself.
            float bestDepth = std::numeric_limits<float>::infinity();
            glm::vec3 bestX = x[i], bestNormal(0.0f);
            for (int axis = 0; axis < 3; ++axis)
                for (float side : {-1.0f, 1.0f}) {
                    const float travel = he[axis] - side * q[axis];  // distance to that face
                    if (travel >= bestDepth) continue;
                    glm::vec3 target = x[i];
                    target[axis] = poses[b].position[axis] + side * he[axis];
                    bool inDomain = true;
                    for (std::size_t p = 0; p < nPlanes && inDomain; ++p)
                        inDomain = planes[p].signedDistance(target) > 1e-4f * kernels_.h;
                    if (!inDomain) continue;
                    bestDepth = travel;
                    bestX = target;
                    bestNormal = glm::vec3(0.0f);
                    bestNormal[axis] = side;
                }
            if (!std::isfinite(bestDepth)) continue;  // the box fills the domain around it
            x[i] = bestX;
            bounce(v[i], bestNormal, poses[b].velocity);
        }
        for (std::size_t p = 0; p < nPlanes; ++p) {
            const float d = planes[p].signedDistance(x[i]);
            if (d < 0.0f) x[i] -= d * planes[p].normal;
        }
    }
}

double Solver::sumInOrder(const std::vector<double>& values) const {
    // A fixed-order sum: the total does not depend on how the loop that filled values was split
    // across threads, so diagnostics are bit-identical for any thread count.
    double s = 0.0;
    for (double x : values) s += x;
    return s;
}

void Solver::collectStats(StepStats& s) {
    const std::size_t n = particles_.size();
    const auto& x = particles_.position;
    const auto& v = particles_.velocity;
    const auto& kind = particles_.kind;
    const float rho0 = static_cast<float>(params_.restDensity);
    const float tolerance = 1e-4f * kernels_.h;
    double errMax = 0.0, vmax = 0.0;
    std::size_t nan = 0, escaped = 0;
    // Kinetic energy, density error, neighbours: one value per particle, summed in order.
    std::vector<double>& ke = energy_;
    std::vector<double>& err = error_;
#pragma omp parallel for schedule(static) reduction(max : errMax, vmax) reduction(+ : nan, escaped)
    for (std::size_t i = 0; i < n; ++i) {
        ke[i] = 0.0;
        err[i] = 0.0;
        if (kind[i]) continue;
        const bool finite = std::isfinite(x[i].x) && std::isfinite(x[i].y) && std::isfinite(x[i].z) &&
                            std::isfinite(v[i].x) && std::isfinite(v[i].y) && std::isfinite(v[i].z) &&
                            std::isfinite(particles_.density[i]);
        if (!finite) { ++nan; continue; }
        for (const Plane& p : planes_)
            if (p.signedDistance(x[i]) < -tolerance) { ++escaped; break; }
        const double speed2 = glm::dot(v[i], v[i]);
        ke[i] = 0.5 * particles_.mass[i] * speed2;
        vmax = std::max(vmax, std::sqrt(speed2));
        err[i] = std::abs(particles_.density[i] / rho0 - 1.0);
        errMax = std::max(errMax, err[i]);
    }
    const double fluid = static_cast<double>(std::max<std::size_t>(1, fluidCount_));
    s.kineticEnergy = sumInOrder(ke);
    s.densityErrorMax = errMax;
    s.densityErrorMean = sumInOrder(err) / fluid;
    s.maxSpeed = vmax;
    s.nanCount = nan;
    s.escaped = escaped;
    double neighbors = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        if (!kind[i]) neighbors += neighborCount_[i];
    s.neighborsPerParticle = neighbors / fluid;
}

StepStats Solver::step(double maxDt) {
    if (params_.threads > 0) omp_set_num_threads(params_.threads);
    const auto t0 = Clock::now();
    StepStats s;

    // 1. obstacles are already at time t: placed at the end of the previous step (or at setup)
    const auto tGrid = Clock::now();
    findNeighbors();                                 // 2. neighbour search
    s.neighborMs = msSince(tGrid);
    computeDensityPressure();                        // 3. density and pressure
    computeForces();                                 // 4. accelerations

    // 5. time step from the maxima over the particles (obstacles included in the speed: a fast
    // obstacle must not jump through the fluid in one step).
    const std::size_t n = particles_.size();
    const auto& v = particles_.velocity;
    const auto& a = particles_.acceleration;
    const Eos eos(params_);
    double vmax = 0.0, amax = 0.0, cmax = 0.0;
#pragma omp parallel for schedule(static) reduction(max : vmax, amax, cmax)
    for (std::size_t i = 0; i < n; ++i) {
        const double vi = glm::length(v[i]);
        if (std::isfinite(vi)) vmax = std::max(vmax, vi);
        if (particles_.kind[i]) continue;
        const double ai = glm::length(a[i]);
        if (std::isfinite(ai)) amax = std::max(amax, ai);
        cmax = std::max(cmax, static_cast<double>(eos.soundSpeed(particles_.density[i])));
    }
    const DtCriteria crit = timeStepCriteria(params_, vmax, amax, cmax);
    s.dtVelocity = crit.velocity;
    s.dtAcceleration = crit.acceleration;
    s.dtSoundSpeed = crit.soundSpeed;
    s.maxAcceleration = amax;
    s.maxSoundSpeed = cmax;
    double dt = std::min(crit.min(), params_.maxTimeStep);
    s.dtCollapsed = dt < params_.minTimeStep;
    if (dt >= maxDt) dt = maxDt;                       // land exactly on the frame time
    else if (dt > 0.5 * maxDt) dt = 0.5 * maxDt;       // two equal steps rather than a sliver
    s.dt = dt;

    integrate(dt);                                   // 6. integrate the fluid
    time_ += dt;
    placeObstacles(time_, dt);                       // obstacles at the new time (for the
                                                     // boundaries, the next step, the snapshot)
    applyBoundaries(dt);                             // 7. planes and boxes: never inside them
    collectStats(s);                                 // 8. diagnostics
    s.time = time_;
    s.simulateMs = msSince(t0) - s.neighborMs;
    last_ = s;
    return s;
}

FrameStats Solver::advanceTo(double frameEnd, const std::function<void()>& betweenSteps) {
    FrameStats f;
    while (time_ < frameEnd) {
        if (betweenSteps) betweenSteps();
        const double remaining = frameEnd - time_;
        StepStats s = step(remaining);
        if (s.dt == remaining) { time_ = frameEnd; s.time = frameEnd; }
        f.add(s);
        if (divergence(s)) break;
    }
    f.time = time_;
    return f;
}

std::optional<std::string> Solver::divergence(const StepStats& s) const {
    char buf[320];
    if (s.nanCount > 0) {
        std::snprintf(buf, sizeof buf, "%zu fluid particles have a NaN or infinite position or velocity", s.nanCount);
        return std::string(buf);
    }
    if (s.escaped > 0) {
        std::snprintf(buf, sizeof buf, "%zu fluid particles left the domain", s.escaped);
        return std::string(buf);
    }
    if (s.densityErrorMax > params_.maxDensityError) {
        std::snprintf(buf, sizeof buf,
                      "density error %.3g exceeds max_density_error %.3g: the fluid is compressing without "
                      "bound (pressure stiffness too low, or the time step too large for it)",
                      s.densityErrorMax, params_.maxDensityError);
        return std::string(buf);
    }
    if (s.dtCollapsed) {
        std::snprintf(buf, sizeof buf,
                      "time step collapsed to %.3g s (max acceleration %.3g m/s^2, max speed %.3g m/s): pressure "
                      "stiffness too high for this time step, or particles are colliding violently",
                      std::min({s.dtVelocity, s.dtAcceleration, s.dtSoundSpeed}), s.maxAcceleration, s.maxSpeed);
        return std::string(buf);
    }
    return std::nullopt;
}

std::size_t Solver::gridMemoryBytes() const {
    return params_.gridKind() == GridKind::Hash ? hashGrid_->memoryBytes() : sortedGrid_->memoryBytes();
}

std::size_t Solver::memoryBytes() const {
    std::size_t bytes = gridMemoryBytes();
    particles_.forEachArray([&bytes](const auto& a) {
        bytes += a.capacity() * sizeof(typename std::decay_t<decltype(a)>::value_type);
    });
    bytes += neighborCount_.capacity() * sizeof(float) + (energy_.capacity() + error_.capacity()) * sizeof(double);
    return bytes;
}

}  // namespace sph
