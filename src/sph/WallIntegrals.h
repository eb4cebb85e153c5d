// The boundary planes as a continuum: what the fluid beyond a plane would contribute to a
// particle at distance d from it, if that space were filled with fluid mirroring the particle.
//
//   density:   rho_i = rho_fluid_i / (1 - sum_planes Wint(d))      Wint(d) = int_{beyond} W_poly6 dV
//   pressure:  a_i += (P_i / rho_i) sum_planes G(d) n               G(d)    = int_{beyond} -dW_spiky/dr (z/r) dV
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

    // Fraction of the Poly6 kernel's mass beyond a plane at distance d (0.5 at d = 0, 0 for d >= h).
    float density(float d) const { return lookup(densityTable_, d); }
    // Spiky-gradient integral beyond the plane, along the plane's normal (1/m units).
    float gradient(float d) const { return lookup(gradientTable_, d); }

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
    float h_ = 0.0f, invStep_ = 0.0f;
    std::array<float, kSamples + 1> densityTable_{}, gradientTable_{};
};

}  // namespace sph
