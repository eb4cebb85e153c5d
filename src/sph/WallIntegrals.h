// The boundary planes as a continuum: what the fluid beyond a plane would contribute to a
// particle at distance d from it, if that space were filled with fluid mirroring the particle.
//
//   density:   rho_i = rho_fluid_i / (1 - sum_planes Wint(d))      Wint(d) = int_{beyond} W_poly6 dV
//   pressure:  a_i += (P_i / rho_i) sum_planes G(d) n               G(d)    = int_{beyond} -dW_spiky/dr (z/r) dV
//   viscosity: a_i -= 2 nu (v_i . n) n L(d)                         L(d)    = int_{beyond} lap W_visc dV
//
// Near an edge or corner the half-spaces overlap: the density uses the product of the inside
// fractions (see Solver::finishDensity), while the pushes of the planes simply add, which
// over-counts the overlap there; particles at the edges of a resting block keep a small jitter.
//
// (the mirrored fluid moves with the particle along the plane and against it across it, so
// only the normal velocity is damped: a free-slip wall.) The viscosity term matters: the
// pressure term depends on the particle's own pressure, which its neighbours change, so alone it
// is not conservative and pumps energy into particles resting on a wall; the mirrored fluid's
// viscosity takes that out.
//
// (the SPH sums over mirrored particles, m_j/rho_j -> dV and P_j = P_i, become these half-space
// integrals.) Without them a particle at a wall misses up to half its neighbours: its density
// reads low, the wall pushes back only through an ad-hoc repulsion, and under a tall column the
// bottom layers are squeezed onto the floor without bound. With them a resting column stands on
// the floor with its hydrostatic pressure (Kulasegaram et al. 2004; Ferrand et al. 2013 use the
// same idea). The paper's repulsive force (boundary_repulsion) remains available on top.
//
// Both integrals depend only on d/h; they are tabulated once per smoothing radius.
#pragma once

#include <array>

namespace sph {

class WallIntegrals {
public:
    explicit WallIntegrals(float h = 0.2f) { setRadius(h); }
    void setRadius(float h);
    // Scales the integrals so that a particle in the first layer of a resting cubic lattice of
    // this spacing reads exactly the rest density. The continuum integral is biased on a
    // lattice (3.3 % too much at h = 2 spacings): under a stiff equation of state that bias is
    // a large spurious pressure at every wall. Returns the factor applied.
    float calibrate(float spacing);

    // Fraction of the Poly6 kernel's mass beyond a plane at distance d (0.5 at d = 0, 0 for d >= h).
    float density(float d) const { return scale_ * lookup(densityTable_, d); }
    // Spiky-gradient integral beyond the plane, along the plane's normal (1/m units).
    float gradient(float d) const { return scale_ * lookup(gradientTable_, d); }
    // Viscosity-kernel Laplacian integral beyond the plane (1/m^2 units).
    float laplacian(float d) const { return lookup(laplacianTable_, d); }

private:
    static constexpr int kSamples = 256;
    float lookup(const std::array<float, kSamples + 1>& t, float d) const {
        if (d >= h_) return 0.0f;
        const float q = (d > 0.0f ? d : 0.0f) * invStep_;
        const int k = static_cast<int>(q);
        if (k >= kSamples) return t[kSamples];
        const float f = q - static_cast<float>(k);
        return t[k] + f * (t[k + 1] - t[k]);
    }
    float h_ = 0.0f, invStep_ = 0.0f, scale_ = 1.0f;
    std::array<float, kSamples + 1> densityTable_{}, gradientTable_{}, laplacianTable_{};
};

}  // namespace sph
