#include "scenario/wall_press.hpp"

#include "engine/stable_step.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace ob {

namespace {

/// Spreads the low 21 bits of v to every third bit (Morton interleave).
std::uint64_t spread_bits(std::uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
}

}  // namespace

std::vector<std::size_t> morton_order(const ParticleStore& p, double cell) {
    const std::size_t n = p.size();
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    for (const Vec3& x : p.position) lo = lo.cwiseMin(x);
    std::vector<std::uint64_t> key(n);
    for (std::size_t k = 0; k < n; ++k) {
        const Vec3 c = (p.position[k] - lo) / cell;
        auto q = [](double v) { return static_cast<std::uint64_t>(std::clamp(v, 0.0, 2097151.0)); };
        key[k] = spread_bits(q(c.x())) | spread_bits(q(c.y())) << 1 | spread_bits(q(c.z())) << 2;
    }
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
    return order;
}

BuiltSpecimen build_imported_specimen(const ImportedSpecimen& spec, const std::vector<Material>& materials) {
    BuiltSpecimen out;
    ParticleStore& p = out.particles;
    p.reserve(spec.spheres.size());
    double r_max = 0.0;
    for (const ImportedSphere& s : spec.spheres) {
        if (s.type >= spec.types.size()) throw std::invalid_argument("build_imported_specimen: unknown type");
        const BasicType& t = spec.types[s.type];
        ParticleInit init;
        init.position = s.position;
        init.radius = s.radius;
        init.density = materials.at(t.material).density;
        init.material = t.material;
        init.type = s.type;
        p.add(init);
        r_max = std::max(r_max, s.radius);
    }
    if (!p.empty()) {
        const std::vector<std::size_t> order = morton_order(p, 2.0 * r_max);
        p.reorder(order);
    }

    // Bonds in the order of their ends' storage indices, so the bond loop walks memory forward.
    struct Listed {
        std::uint32_t lo, hi;  // storage indices
        ParticleId a, b;
    };
    std::vector<Listed> listed;
    listed.reserve(spec.bonds.size());
    for (const auto& [i, j] : spec.bonds) {
        if (i >= p.size() || j >= p.size() || i == j)
            throw std::invalid_argument("build_imported_specimen: bond to a missing sphere");
        const auto si = static_cast<std::uint32_t>(p.index_of(i));
        const auto sj = static_cast<std::uint32_t>(p.index_of(j));
        listed.push_back({std::min(si, sj), std::max(si, sj), i, j});
    }
    std::sort(listed.begin(), listed.end(),
              [](const Listed& x, const Listed& y) { return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi; });
    for (const Listed& l : listed) {
        const std::uint16_t ta = p.type[l.lo];
        const std::uint16_t tb = p.type[l.hi];
        const BondPairRule* rule = spec.rules.find(ta, tb);
        if (!rule) {
            auto name = [&](std::uint16_t t) {
                return t < spec.types.size() ? spec.types[t].name : std::to_string(t);
            };
            throw MissingBondRule(ta, tb,
                                  "no bond parameters for the particle pair " + name(ta) + " - " + name(tb) +
                                      " (listed bond " + std::to_string(l.a) + " - " + std::to_string(l.b) +
                                      ")");
        }
        out.bonds.add(l.a, l.b, bond_parameters(*rule, p.radius[l.lo], p.radius[l.hi]));
    }
    return out;
}

double wall_press_top(const WallPressSpec& press, const ParticleStore& p) {
    if (press.top_z) return *press.top_z;
    double top = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < p.size(); ++k) top = std::max(top, p.position[k].z() + p.radius[k]);
    return top;
}

std::unique_ptr<Simulation> make_wall_press(BuiltSpecimen specimen, MaterialTable materials,
                                            const WallPressSetup& setup) {
    const ParticleStore& p = specimen.particles;
    const double top = wall_press_top(setup.press, p);
    // Domain: the specimen's box grown by its size on every side (a particle beyond it has blown up).
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo;
    for (std::size_t k = 0; k < p.size(); ++k) {
        lo = lo.cwiseMin(p.position[k] - Vec3::Constant(p.radius[k]));
        hi = hi.cwiseMax(p.position[k] + Vec3::Constant(p.radius[k]));
    }
    lo.z() = std::min(lo.z(), setup.press.bottom_z);
    hi.z() = std::max(hi.z(), top);
    const Vec3 extent = hi - lo;

    SimulationSettings s;
    s.dt = setup.dt;
    s.gravity = setup.gravity;
    s.contact = setup.contact;
    s.bond = setup.bond_law;
    s.threads = setup.threads;
    s.domain_lo = lo - extent;
    s.domain_hi = hi + extent;
    s.max_overlap_ratio = setup.max_overlap_ratio;
    s.neighbor.skin = setup.neighbor_skin;
    s.bonded_contact = setup.bonded_contact;
    auto sim = std::make_unique<Simulation>(std::move(specimen.particles), std::move(materials), s);
    sim->set_bonds(std::move(specimen.bonds));
    sim->add_wall(PlaneWall{.name = "bottom",
                            .point = Vec3(0.0, 0.0, setup.press.bottom_z),
                            .normal = Vec3::UnitZ(),
                            .velocity = Vec3::Zero(),
                            .material = setup.press.wall_material});
    sim->add_wall(PlaneWall{.name = "top",
                            .point = Vec3(0.0, 0.0, top),
                            .normal = -Vec3::UnitZ(),
                            .velocity = Vec3(0.0, 0.0, -setup.press.top_speed),
                            .material = setup.press.wall_material});
    return sim;
}

TimeStepReport wall_press_time_step(const BuiltSpecimen& specimen, const MaterialTable& mt,
                                    MaterialIndex wall_material, double speed,
                                    const TimeStepSettings& criteria, const ContactLaw& law) {
    TimeStepReport r;
    r.safety_factor = criteria.safety_factor;
    const ParticleStore& p = specimen.particles;
    const double v = criteria.max_impact_speed > 0.0 ? criteria.max_impact_speed : speed;
    double t_r = std::numeric_limits<double>::infinity();
    double t_c = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < p.size(); ++k) {
        const Material& m = mt.material(p.material[k]);
        t_r = std::min(t_r, rayleigh_time_step(p.radius[k], m.density, m.shear_modulus(), m.poisson_ratio));
        const PairCoefficients& cw = mt.pair(p.material[k], wall_material);
        t_c = std::min(t_c, contact_duration(law, p.mass[k], p.radius[k], cw, v));
        const PairCoefficients& cp = mt.pair(p.material[k], p.material[k]);
        t_c = std::min(t_c, contact_duration(law, 0.5 * p.mass[k], 0.5 * p.radius[k], cp, v));
    }
    char d[160];
    std::snprintf(d, sizeof d, "%.3g x T_R, T_R = %.4g s (smallest particle)", criteria.rayleigh_fraction,
                  t_r);
    if (uses_rayleigh_criterion(law)) r.criteria.push_back({"rayleigh", criteria.rayleigh_fraction * t_r, d});
    r.criteria.push_back({contact_criterion_name(law), t_c / criteria.steps_per_contact,
                          contact_criterion_detail(law, criteria.steps_per_contact, t_c, v)});
    add_bond_criteria(r, p, specimen.bonds, criteria.bond_step);
    finalise(r);
    return r;
}

WallPressSummary summarise_wall_press(const Simulation& sim, double top_start) {
    WallPressSummary s;
    const ParticleStore& p = sim.particles();
    const BondStore& b = sim.bonds();
    s.particles = p.size();
    s.bonds = b.size();
    s.bonds_intact = b.intact_count();
    for (std::size_t k = 0; k < b.size(); ++k) {
        if (b.failure[k] == BondFailure::tension) ++s.bonds_broken_tension;
        if (b.failure[k] == BondFailure::shear) ++s.bonds_broken_shear;
    }
    for (double d : sim.pair_overlap()) s.contacts += d > 0.0 ? 1 : 0;
    const auto& walls = sim.walls();
    s.top_travel = top_start - walls.at(1).point.z();
    for (std::size_t k = 0; k < p.size(); ++k) {
        s.bottom_force += sim.wall_contact(0, k).force.z();
        s.top_force -= sim.wall_contact(1, k).force.z();
    }
    s.energy = sim.energy();
    std::uint64_t h = 1469598103934665603ULL;
    auto mix = [&](const Vec3& v) {
        for (int c = 0; c < 3; ++c) {
            std::uint64_t bits;
            std::memcpy(&bits, &v[c], sizeof bits);
            for (int byte = 0; byte < 8; ++byte) {
                h ^= (bits >> (8 * byte)) & 0xff;
                h *= 1099511628211ULL;
            }
        }
    };
    for (std::size_t id = 0; id < p.size(); ++id) {
        const std::size_t k = p.index_of(static_cast<ParticleId>(id));
        mix(p.position[k]);
        mix(p.velocity[k]);
        mix(p.angular_velocity[k]);
    }
    s.state_hash = h;
    s.kinetic_energy = s.energy.kinetic_translational;
    return s;
}

}  // namespace ob
