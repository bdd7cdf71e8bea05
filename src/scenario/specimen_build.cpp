#include "scenario/specimen_build.hpp"

#include "core/error.hpp"

#include <fmt/format.h>

#include <chrono>

namespace ob {

CheckedSpecimen build_checked_specimen(const std::string& file, const SpecimenSpec& spec,
                                       const std::vector<BasicType>& types, const MaterialTable& materials,
                                       const BondFormationRules& rules, int threads, PackingCache* packings) {
    CheckedSpecimen c;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        c.specimen = build_specimen(spec, types, materials, rules, threads, packings);
    } catch (const std::invalid_argument& e) {
        throw InputError(file, 0, "specimen", e.what());
    } catch (const MissingBondRule& e) {
        throw InputError(file, 0, "bonds", e.what());
    }
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    c.stats = specimen_stats(c.specimen.particles, c.specimen.bonds, threads);
    const SpecimenStats& st = c.stats;
    if (st.max_overlap_ratio > spec.max_overlap_ratio || st.mean_overlap_ratio > spec.mean_overlap_ratio)
        throw NumericalError(fmt::format(
            "the packing did not relax enough: max overlap {:.3g}, mean {:.3g} of the smaller radius (limits "
            "{:.3g}, "
            "{:.3g}) after {} sweeps; raise specimen.packing.max_sweeps or lower the fill fraction",
            st.max_overlap_ratio, st.mean_overlap_ratio, spec.max_overlap_ratio, spec.mean_overlap_ratio,
            c.specimen.packing.sweeps));
    return c;
}

}  // namespace ob
