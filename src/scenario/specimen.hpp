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
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ob {

struct SpecimenSpec {
    Envelope envelope;
    std::vector<std::size_t> counts;  ///< per basic type (after resolving fractions)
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

struct Specimen {
    ParticleStore particles;
    BondStore bonds;
    Envelope envelope;
    Quat rotation = Quat::Identity();  ///< applied about the origin after packing
    double particle_density = 0.0;
    std::string density_basis;  ///< "material", "given" or "ore_density"
    PackingResult packing;
};

/// Builds the specimen; throws std::invalid_argument for impossible specs and std::runtime_error if the
/// packing does not meet the overlap limits.
Specimen build_specimen(const SpecimenSpec& spec, const std::vector<BasicType>& types, const MaterialTable& materials,
                        const BondFormationRules& rules, int threads);

}  // namespace ob
