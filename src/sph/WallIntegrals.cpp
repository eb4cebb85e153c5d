#include "WallIntegrals.h"

#include <cmath>

namespace sph {

namespace {

// The integrals for h = 1, as functions of q = d/h. The density fraction is dimensionless; the
// gradient integral scales as 1/h. Computed once per process.
struct UnitTables {
    static constexpr int n = 256;
    std::array<float, n + 1> density{}, gradient{};
    UnitTables() {
        const double pi = 3.14159265358979323846;
        const double poly6 = 315.0 / (64.0 * pi), spiky = 45.0 / pi;
        const int nz = 300, nr = 300;
        for (int k = 0; k <= n; ++k) {
            const double d = static_cast<double>(k) / n;
            double wint = 0.0, gint = 0.0;
            const double dz = (1.0 - d) / nz;
            for (int a = 0; a < nz; ++a) {
                const double z = d + (a + 0.5) * dz;
                const double s = 1.0 - z * z;
                // Poly6 over the disc at height z is analytic: pi c (h^2 - z^2)^4 / 4.
                wint += pi * poly6 * s * s * s * s / 4.0 * dz;
                // Spiky gradient along the normal, |W'(r)| z / r, over the disc of radius sqrt(1 - z^2).
                const double R = std::sqrt(s), dr = R / nr;
                double disc = 0.0;
                for (int b = 0; b < nr; ++b) {
                    const double rho = (b + 0.5) * dr;
                    const double r = std::sqrt(rho * rho + z * z);
                    if (r < 1.0) disc += spiky * (1.0 - r) * (1.0 - r) * (z / r) * 2.0 * pi * rho * dr;
                }
                gint += disc * dz;
            }
            density[k] = static_cast<float>(wint);
            gradient[k] = static_cast<float>(gint);
        }
    }
};

const UnitTables& unitTables() {
    static const UnitTables tables;
    return tables;
}

}  // namespace

void WallIntegrals::setRadius(float h) {
    h_ = h;
    invStep_ = kSamples / h;
    const UnitTables& u = unitTables();
    static_assert(UnitTables::n == kSamples);
    for (int k = 0; k <= kSamples; ++k) {
        densityTable_[k] = u.density[k];
        gradientTable_[k] = u.gradient[k] / h;
    }
}

}  // namespace sph
