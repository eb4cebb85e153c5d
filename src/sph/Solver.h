// The SPH solver of the paper's section 4: one explicit function of (parameters, state) per
// stage. A step runs, in order of execution:
//   1. obstacles     obstacle particles are at the scene's pose for time t (placed at the end
//                    of the previous step, or at set-up)
//   2. neighbours    rebuild the spatial grid (paper's hash grid, or the sorted grid, which
//                    also re-orders every particle array by cell)
//   3. density       rho_i = sum_j m_j W_poly6, clamped at rho0; P_i from the EOS
//   4. forces        pressure (Spiky gradient), viscosity (viscosity Laplacian), gravity,
//                    boundary planes (the pressure of the mirrored fluid beyond them)
//   5. time step     dt = C * min(h / max(1, v_max), sqrt(h / a_max), h / c_max), capped
//   6. integrate     leapfrog: v += a (dt_prev + dt)/2, x += v dt (fluid only)
//   7. boundaries    obstacles move to time t + dt; fluid bounces off planes and obstacle boxes
//                    with restitution: no particle ends outside a plane or inside a box
//   8. statistics    density error, speed, energy, NaN and escape counts
// Parameters, obstacle motions and planes change only between steps (setParams etc.).
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "Eos.h"
#include "Kernels.h"
#include "ParticleSet.h"
#include "Scene.h"
#include "Stats.h"
#include "WallIntegrals.h"

namespace sph {

class HashGrid;
class SortedGrid;

// Thrown for a scene that cannot be built (bad counts, invalid parameters, ...).
struct SceneError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class Solver {
public:
    explicit Solver(const SceneDesc& scene);
    ~Solver();
    Solver(const Solver&) = delete;
    Solver& operator=(const Solver&) = delete;

    // --- between steps -----------------------------------------------------------------
    // Validates first; on error throws SceneError naming the parameter and changes nothing.
    void setParams(const SolverParams& p);
    // Hot reload: new motions for the obstacles, matched by index (same count required).
    void setObstacleMotions(const std::vector<ObstacleDesc>& obstacles);
    void setPlanes(const std::vector<Plane>& planes);

    // --- stepping ----------------------------------------------------------------------
    // One adaptive step, never longer than maxDt.
    StepStats step(double maxDt = std::numeric_limits<double>::infinity());
    // Steps until time() == frameEnd exactly (the last step is shortened to land on it).
    // Stops early, returning what it has, if a step reports divergence. betweenSteps, when
    // given, runs before every step: the point where scripts and UI may change inputs.
    FrameStats advanceTo(double frameEnd, const std::function<void()>& betweenSteps = {});

    // --- state -------------------------------------------------------------------------
    double time() const { return time_; }
    const SolverParams& params() const { return params_; }
    const Kernels& kernels() const { return kernels_; }
    // Velocities are the leapfrog's half-step velocities v_{n+1/2} (see integrate()).
    const ParticleSet& particles() const { return particles_; }
    ParticleSet& mutableParticles() { return particles_; }  // tests and fault injection
    const std::vector<Plane>& planes() const { return planes_; }
    const std::vector<ObstacleDesc>& obstacles() const { return obstacles_; }
    const ObstaclePose& obstaclePose(std::size_t o) const { return obstaclePoses_[o]; }  // centre, velocity
    std::size_t fluidCount() const { return fluidCount_; }
    std::size_t obstacleCount() const { return particles_.size() - fluidCount_; }
    double particleSpacing() const { return spacing_; }
    const StepStats& lastStep() const { return last_; }
    std::size_t gridMemoryBytes() const;
    std::size_t memoryBytes() const;  // particles + grid

    // A copy of the dynamic state (particles, time, integrator memory), to rewind to after a
    // divergence. Parameters, planes and obstacles are not part of it.
    struct State {
        ParticleSet particles;
        double time = 0.0, previousDt = 0.0;
    };
    State saveState() const { return {particles_, time_, previousDt_}; }
    void restoreState(const State& s);

    // Why the run should stop (NaN, escapes, density error, step collapse), or nothing.
    std::optional<std::string> divergence(const StepStats& s) const;

    // The three time-step criteria of section 4.2 for given maxima; the step is their minimum.
    struct DtCriteria { double velocity, acceleration, soundSpeed; double min() const; };
    static DtCriteria timeStepCriteria(const SolverParams& p, double vmax, double amax, double cmax);

private:
    void buildParticles(const SceneDesc& scene);
    void placeObstacles(double t);
    void findNeighbors();
    void computeDensityPressure();
    void computeForces();
    void integrate(double dt);
    void applyBoundaries();
    void collectStats(StepStats& s);

    struct ForceSums;
    void gatherPairData();
    void finishDensity(std::size_t i, float sum, float count);
    glm::vec3 finishAcceleration(std::size_t i, const ForceSums& f) const;
    template <class Grid> void densityPass(const Grid& g);
    template <class Grid> void forcePass(const Grid& g);
    void densityPassSorted(const SortedGrid& g);
    void forcePassSorted(const SortedGrid& g);
    double sumInOrder(const std::vector<double>& v) const;

    SolverParams params_;
    Kernels kernels_;
    Eos eos_;
    WallIntegrals walls_;
    float repulsionRange_ = 0.1f, repulsionAtContact_ = 0.0f;  // boundary planes, per step
    float gradientCorrection_ = 1.0f;  // symmetric pressure force: 1 / the lattice's gradient moment
    ParticleSet particles_;
    std::vector<Plane> planes_;
    std::vector<ObstacleDesc> obstacles_;
    std::vector<ObstaclePose> obstaclePoses_;
    std::unique_ptr<HashGrid> hashGrid_;
    std::unique_ptr<SortedGrid> sortedGrid_;
    std::vector<float> neighborCount_;  // per particle, from the density pass
    // Flat per-particle copies for the pair loops (see gatherPairData).
    std::vector<float> px_, py_, pz_, vx_, vy_, vz_, meff_, vol_;
    // The pressure term of a pair is (pterm_i + pterm_j) pweight_j: P and V for the paper's
    // form, P / rho^2 and m for the symmetric one (see finishDensity).
    std::vector<float> pterm_, pweight_;
    std::vector<std::byte> permuteScratch_;  // reused by the sorted grid's re-ordering
    std::vector<double> energy_, error_;  // per-particle values summed in a fixed order
    std::size_t fluidCount_ = 0;
    double spacing_ = 0.1;
    double time_ = 0.0;
    double previousDt_ = 0.0;  // the leapfrog kick spans half of the previous and this step
    StepStats last_;
};

}  // namespace sph
