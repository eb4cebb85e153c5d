#include "Solver.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "Eos.h"
#include "HashGrid.h"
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

// The first moment of the Spiky gradient over a cubic lattice of spacing s:
// sum_j V_j (x_j - x_i)_y (grad_i W_ij)_y, which is 1 for the continuum kernel (a consistent
// gradient) and less on a lattice: 0.956 at h = 2 spacings. Its inverse corrects the symmetric
// pressure force, so that a resting column carries its hydrostatic pressure and not 4.6 % more.
double latticeGradientMoment(const Kernels& k, double s) {
    const int n = static_cast<int>(std::ceil(k.h / s));
    double sum = 0.0;
    for (int a = -n; a <= n; ++a)
        for (int b = -n; b <= n; ++b)
            for (int c = -n; c <= n; ++c) {
                const double r = std::sqrt(static_cast<double>(a * a + b * b + c * c)) * s;
                if (r <= 0.0 || r >= k.h) continue;
                // grad_i W points from i towards j: its y component is |W'| (b s) / r.
                sum += s * s * s * (b * s) * (-k.spikyGradientMagnitude(static_cast<float>(r))) * (b * s) / r;
            }
    return sum;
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
    gradientCorrection_ = static_cast<float>(1.0 / latticeGradientMoment(kernels_, spacing_));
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
    placeObstacles(0.0);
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
        gradientCorrection_ = static_cast<float>(1.0 / latticeGradientMoment(kernels_, spacing_));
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
    placeObstacles(time_);
}

void Solver::setPlanes(const std::vector<Plane>& planes) { planes_ = planes; }

void Solver::restoreState(const State& s) {
    if (s.particles.size() != particles_.size())
        throw SceneError("the saved state has " + std::to_string(s.particles.size()) + " particles, the scene " +
                         std::to_string(particles_.size()));
    particles_ = s.particles;
    time_ = s.time;
    previousDt_ = s.previousDt;
    placeObstacles(time_);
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
    if (!identity) particles_.permute(order, permuteScratch_);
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
    long long neighbors = 0;  // whole numbers: an exact, thread-independent sum
    // Kinetic energy and density error: one value per particle, summed in order.
    std::vector<double>& ke = energy_;
    std::vector<double>& err = error_;
#pragma omp parallel for schedule(static) reduction(max : errMax, vmax) reduction(+ : nan, escaped, neighbors)
    for (std::size_t i = 0; i < n; ++i) {
        ke[i] = 0.0;
        err[i] = 0.0;
        if (kind[i]) continue;
        neighbors += static_cast<long long>(neighborCount_[i]);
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
    s.neighborsPerParticle = static_cast<double>(neighbors) / fluid;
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
    placeObstacles(time_);                           // obstacles at the new time (for the
                                                     // boundaries, the next step, the snapshot)
    applyBoundaries();                               // 7. planes and boxes: never inside them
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
