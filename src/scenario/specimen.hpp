#pragma once
// Specimen builder: an ore lump as bonded basic particles. Counts per basic type (or volume fractions and
// a target fill fraction, from which counts are computed), a dense random packing in the envelope,
// particle density given or derived from the ore density, bonds formed by the size-pair rules (their
// strengths optionally scattered per bond, scenario/heterogeneity.hpp), an optional random rotation for
// replicates.
#include "physics/material.hpp"
#include "scenario/bonding.hpp"
#include "scenario/envelope.hpp"
#include "scenario/packing.hpp"
#include "scenario/packing_cache.hpp"
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ob {

/// Counts that follow the envelope's volume (a polyhedron drawn per seed): with weights w_k per basic
/// type of volume v_k and the solid fraction phi, n_k = round(w_k phi V / sum_j w_j v_j), so the counts
/// keep the proportions of the weights and the particles fill phi of the envelope's volume V.
struct CountScaling {
    std::vector<double>
        weights;  ///< per basic type: the configured counts, or f_k / v_k from volume fractions
    double solid_fraction = 0.0;  ///< phi
    bool from_counts = true;      ///< the weights are configured counts (else volume fractions over v_k)
};

struct SpecimenSpec {
    Envelope envelope;
    std::vector<std::size_t>
        counts;  ///< per basic type (after resolving fractions; ignored with count_scaling)
    std::optional<CountScaling> count_scaling;  ///< counts from the drawn envelope's volume instead
    std::uint64_t seed = 1;
    bool random_rotation = false;
    std::optional<double> particle_density;  ///< kg/m^3, given
    std::optional<double> ore_density;       ///< kg/m^3: particle density = ore density / fill fraction
    double max_overlap_ratio = 0.02;         ///< acceptance limits (overlap / smaller radius)
    double mean_overlap_ratio = 0.005;
    PackingSettings packing;
};

/// Counts from volume fractions and a target fill fraction: n_k = round(f phi V / v_k).
std::vector<std::size_t> counts_from_fractions(const Envelope& env, const std::vector<BasicType>& types,
                                               const std::vector<double>& fractions, double fill_fraction);
/// Counts by the scaling rule for an envelope of volume `volume` (m^3).
std::vector<std::size_t> scaled_counts(const CountScaling& scaling, const std::vector<BasicType>& types,
                                       double volume);

struct Specimen {
    ParticleStore particles;
    BondStore bonds;
    Envelope envelope;                 ///< as packed (a polyhedron: the one drawn from the seed)
    std::vector<std::size_t> counts;   ///< per basic type, as packed
    Quat rotation = Quat::Identity();  ///< applied about the origin after packing
    double particle_density = 0.0;
    std::string density_basis;  ///< "material", "given" or "ore_density"
    PackingResult packing;
    std::size_t flaw_planes = 0;  ///< flaw planes drawn (BondFormationRules::flaws)
    std::size_t flaw_bonds = 0;   ///< bonds they weakened
};

/// Builds the specimen; throws std::invalid_argument for impossible specs and std::runtime_error if the
/// packing does not meet the overlap limits. With `packings` the packing comes from that cache when it
/// holds it (the same bits as packing it again).
Specimen build_specimen(const SpecimenSpec& spec, const std::vector<BasicType>& types,
                        const MaterialTable& materials, const BondFormationRules& rules, int threads,
                        PackingCache* packings = nullptr);

}  // namespace ob
