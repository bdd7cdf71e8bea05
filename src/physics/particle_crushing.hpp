#pragma once
// Crushable basic particles: a sphere crushes when a contact loads it past its strength; it goes on as a
// smaller remnant of the same mass, and the sieves count its mass as fines sized by a Gates-Gaudin-
// Schuhmann distribution (docs/models/particle_crushing.md).
//
// Strength (McDowell & Bolton 1998, "On the micromechanics of crushable aggregates", Geotechnique 48(5)):
// the induced tensile stress of a grain under diametral load F is sigma = F / d^2, and the survival
// probability of a grain of diameter d at stress sigma is Weibull's, with the volume size effect,
//     P_s(d, sigma) = exp(-(d / d0)^3 (sigma / sigma0)^m),
// so the characteristic strength (P_s = 1/e) of a grain of diameter d is sigma0 (d / d0)^(-3/m) and one
// grain's strength, from a uniform draw u on [0, 1), is
//     sigma = sigma0 (d / d0)^(-3/m) (-ln(1 - u))^(1/m),   F_crush = sigma d^2.
// Criterion (Lobo-Guerrero & Vallejo 2005; Ben-Nun & Einav 2010 use the same contact-force form): the
// largest compressive normal force of the particle's contacts (with particles, walls and the hammer) at
// an evaluation reaches F_crush. Bond forces are the cement's and are not counted.
// Product: the crushed grain's mass passes a sieve of aperture x in the fraction (Schuhmann 1940)
//     P(x) = min(1, (x / d)^alpha).
#include <algorithm>
#include <cmath>

namespace ob {

struct ParticleCrushing {
    double characteristic_strength = 0.0;  ///< sigma0 (Pa) at the reference diameter, > 0
    double reference_diameter = 0.0;       ///< d0 (m), > 0
    double weibull_modulus = 0.0;          ///< m, > 0: the scatter and the size effect
    double fines_exponent = 1.0;           ///< alpha of the crushed grain's product, > 0
    /// The remnant's radius over the grain's, in (0, 1]: the crushed grain goes on as a sphere of the same
    /// mass and this smaller radius (its fines stay in the bed and carry load).
    double remnant_ratio = 0.5;

    /// sigma0 (d / d0)^(-3/m): the strength a grain of diameter d (m) survives with probability 1/e (Pa).
    double characteristic_strength_at(double diameter) const {
        return characteristic_strength * std::pow(diameter / reference_diameter, -3.0 / weibull_modulus);
    }
    /// The force (N) that crushes a grain of diameter d whose strength is the quantile u in [0, 1).
    double crushing_force(double diameter, double u) const {
        const double sigma =
            characteristic_strength_at(diameter) * std::pow(-std::log1p(-u), 1.0 / weibull_modulus);
        return sigma * diameter * diameter;
    }
    /// The survival probability of a grain of diameter d (m) at the diametral force F (N).
    double survival(double diameter, double force) const {
        const double sigma = force / (diameter * diameter);
        return std::exp(-std::pow(diameter / reference_diameter, 3.0) *
                        std::pow(sigma / characteristic_strength, weibull_modulus));
    }
    /// The mass fraction of a crushed grain of diameter d passing aperture x (both m).
    double passing_fraction(double aperture, double diameter) const {
        if (!(aperture < diameter)) return 1.0;
        return std::pow(std::max(aperture, 0.0) / diameter, fines_exponent);
    }
};

}  // namespace ob
