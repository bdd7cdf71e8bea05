#include "scenario/specimen.hpp"

#include "core/rng.hpp"
#include "scenario/heterogeneity.hpp"

#include <cmath>
#include <stdexcept>

namespace ob {

std::vector<std::size_t> counts_from_fractions(const Envelope& env, const std::vector<BasicType>& types,
                                               const std::vector<double>& fractions, double fill_fraction) {
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < types.size(); ++k) {
        const double v = pi / 6.0 * std::pow(types[k].diameter, 3);
        out.push_back(
            static_cast<std::size_t>(std::llround(fractions[k] * fill_fraction * env.volume() / v)));
    }
    return out;
}

std::vector<std::size_t> scaled_counts(const CountScaling& c, const std::vector<BasicType>& types,
                                       double volume) {
    double weighted = 0.0;
    for (std::size_t k = 0; k < types.size(); ++k)
        weighted += c.weights[k] * pi / 6.0 * std::pow(types[k].diameter, 3);
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < types.size(); ++k)
        out.push_back(
            static_cast<std::size_t>(std::llround(c.weights[k] * c.solid_fraction * volume / weighted)));
    return out;
}

Specimen build_specimen(const SpecimenSpec& spec, const std::vector<BasicType>& types,
                        const MaterialTable& mt, const BondFormationRules& rules, int threads,
                        PackingCache* packings) {
    // A polyhedron is drawn from the seed; its counts follow its volume.
    const Envelope envelope = spec.envelope.drawn_for(spec.seed);
    if (spec.count_scaling && spec.count_scaling->weights.size() != types.size())
        throw std::invalid_argument("one count weight per basic type is needed");
    const std::vector<std::size_t> counts =
        spec.count_scaling ? scaled_counts(*spec.count_scaling, types, envelope.volume()) : spec.counts;
    if (counts.size() != types.size()) throw std::invalid_argument("one count per basic type is needed");
    std::size_t total = 0;
    double solid = 0.0;
    for (std::size_t k = 0; k < types.size(); ++k) {
        if (types[k].diameter > envelope.smallest_dimension())
            throw std::invalid_argument("basic type " + types[k].name + " (diameter " +
                                        std::to_string(types[k].diameter * 1e3) +
                                        " mm) is larger than the envelope's smallest dimension");
        total += counts[k];
        solid += counts[k] * pi / 6.0 * std::pow(types[k].diameter, 3);
    }
    if (total == 0) throw std::invalid_argument("the specimen has no particles (all counts are zero)");
    const double fill = solid / envelope.volume();
    if (fill > 0.64)
        throw std::invalid_argument(
            "fill fraction " + std::to_string(fill) +
            " is above what a random packing reaches (about 0.64); use fewer particles");

    Specimen out;
    out.envelope = envelope;
    out.counts = counts;
    std::vector<double> radii;
    std::vector<std::uint16_t> type_of;
    for (std::size_t k = 0; k < types.size(); ++k)
        for (std::size_t c = 0; c < counts[k]; ++c) {
            radii.push_back(0.5 * types[k].diameter);
            type_of.push_back(static_cast<std::uint16_t>(k));
        }
    PackingSettings ps = spec.packing;
    ps.threads = threads;
    out.packing = packings ? packings->pack(envelope, radii, spec.seed, ps)
                           : pack_spheres(envelope, radii, spec.seed, ps);

    // Density: given, derived from the ore density (mass = ore density x envelope volume), or the material's.
    if (spec.particle_density) {
        out.particle_density = *spec.particle_density;
        out.density_basis = "given";
    } else if (spec.ore_density) {
        out.particle_density = *spec.ore_density / fill;
        out.density_basis = "ore_density";
    } else {
        out.density_basis = "material";
    }

    // Optional random rotation about the centre (a uniformly random rotation from the seed's stream).
    if (spec.random_rotation) {
        Rng rng(spec.seed ^ 0x5DEECE66Dull);
        // One draw per declarator (argument evaluation order is unspecified); z, y, x, w is GCC's order.
        const double qz = rng.normal(), qy = rng.normal(), qx = rng.normal(), qw = rng.normal();
        Quat q(qw, qx, qy, qz);
        q.normalize();
        out.rotation = q;
    }
    out.particles.reserve(radii.size());
    for (std::size_t k = 0; k < radii.size(); ++k) {
        const BasicType& t = types[type_of[k]];
        ParticleInit init;
        init.position = out.rotation * out.packing.positions[k];
        init.radius = radii[k];
        init.density =
            out.density_basis == "material" ? mt.material(t.material).density : out.particle_density;
        init.material = t.material;
        init.type = type_of[k];
        out.particles.add(init);
    }
    out.bonds = form_bonds(out.particles, rules, threads);
    // Per-bond strength scatter from the seed's own stream, in bond order (none: no draw, no change).
    scatter_bond_strengths(out.bonds, rules.strength_scatter, spec.seed);
    // Flaw planes from their own stream (a mean of 0: no draw, no change).
    const FlawDraw flaws = weaken_flaw_planes(out.bonds, out.particles, rules.flaws, spec.seed);
    out.flaw_planes = flaws.planes.size();
    out.flaw_bonds = flaws.bonds_weakened;
    return out;
}

}  // namespace ob
