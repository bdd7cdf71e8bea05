#include "scenario/impact.hpp"

#include "engine/simulation.hpp"
#include "engine/stable_step.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ob {

namespace {

double sphere_mass(const MaterialTable& mt, const ImpactBody& b) {
    return mt.material(b.material).density * 4.0 / 3.0 * pi * b.radius * b.radius * b.radius;
}

/// Highest relative speed a contact point can see: translation plus spin surface speeds.
double max_contact_speed(const ImpactSpec& s) {
    double v = (s.projectile.velocity - (s.wall_target ? Vec3::Zero() : s.target.velocity)).norm();
    v += s.projectile.angular_velocity.norm() * s.projectile.radius;
    if (!s.wall_target) v += s.target.angular_velocity.norm() * s.target.radius;
    return v;
}

/// The pair coefficients of the one contact.
const PairCoefficients& impact_coefficients(const CaseSpec& spec, const MaterialTable& mt) {
    const ImpactSpec& s = std::get<ImpactCase>(spec.scenario).impact;
    return mt.pair(s.projectile.material, s.wall_target ? s.wall_material : s.target.material);
}

}  // namespace

ImpactPair impact_pair(const CaseSpec& spec, const MaterialTable& mt) {
    const ImpactSpec& s = std::get<ImpactCase>(spec.scenario).impact;
    ImpactPair p;
    const double m1 = sphere_mass(mt, s.projectile);
    if (s.wall_target) {
        p.effective_youngs = mt.pair(s.projectile.material, s.wall_material).effective_youngs;
        p.effective_radius = s.projectile.radius;
        p.effective_mass = m1;
        p.approach_speed = -s.projectile.velocity.z();
    } else {
        const double m2 = sphere_mass(mt, s.target);
        p.effective_youngs = mt.pair(s.projectile.material, s.target.material).effective_youngs;
        p.effective_radius = s.projectile.radius * s.target.radius / (s.projectile.radius + s.target.radius);
        p.effective_mass = m1 * m2 / (m1 + m2);
        p.approach_speed = -(s.projectile.velocity.z() - s.target.velocity.z());
    }
    return p;
}

HertzPrediction hertz_prediction(const ImpactPair& p) {
    HertzPrediction h;
    const double v = p.approach_speed;
    if (!(v > 0.0)) return h;
    h.max_overlap = std::pow(
        15.0 * p.effective_mass * v * v / (16.0 * p.effective_youngs * std::sqrt(p.effective_radius)), 0.4);
    h.max_normal_force =
        4.0 / 3.0 * p.effective_youngs * std::sqrt(p.effective_radius) * std::pow(h.max_overlap, 1.5);
    h.contact_duration = 2.9432751 * h.max_overlap / v;
    return h;
}

TimeStepReport impact_time_step(const CaseSpec& spec, const MaterialTable& mt) {
    const ImpactSpec& s = std::get<ImpactCase>(spec.scenario).impact;
    const TimeStepSettings& ts = spec.time.criteria;
    TimeStepReport r;
    r.safety_factor = ts.safety_factor;

    // Rayleigh: every deformable sphere (Hertz only: the linear spring's stiffness is not the materials').
    std::vector<const ImpactBody*> bodies{&s.projectile};
    if (!s.wall_target) bodies.push_back(&s.target);
    double t_r = std::numeric_limits<double>::infinity();
    for (const ImpactBody* b : bodies) {
        const Material& m = mt.material(b->material);
        if (m.rigid) continue;
        t_r = std::min(t_r, rayleigh_time_step(b->radius, m.density, m.shear_modulus(), m.poisson_ratio));
    }
    if (uses_rayleigh_criterion(spec.contact)) {
        std::ostringstream d;
        d.precision(4);
        d << ts.rayleigh_fraction << " x T_R, T_R = " << t_r << " s";
        r.criteria.push_back({"rayleigh", ts.rayleigh_fraction * t_r, d.str()});
    }

    // The law's contact duration at the highest expected contact speed.
    ImpactPair pair = impact_pair(spec, mt);
    const double v = ts.max_impact_speed > 0.0 ? ts.max_impact_speed : max_contact_speed(s);
    const double t_c = contact_duration(spec.contact, pair.effective_mass, pair.effective_radius,
                                        impact_coefficients(spec, mt), v);
    if (std::holds_alternative<HertzMindlin>(spec.contact)) {
        std::ostringstream h;  // the text as it always was
        h.precision(4);
        h << "t_c / " << ts.steps_per_contact << ", t_c = " << t_c << " s at " << v << " m/s";
        r.criteria.push_back({"hertz_contact", t_c / ts.steps_per_contact, h.str()});
    } else {
        r.criteria.push_back({contact_criterion_name(spec.contact), t_c / ts.steps_per_contact,
                              contact_criterion_detail(spec.contact, ts.steps_per_contact, t_c, v)});
    }
    finalise(r);
    return r;
}

namespace {

/// The one or two spheres, `gap` apart along z (the wall is the plane z = 0).
ParticleStore impact_spheres(const ImpactSpec& s, const MaterialTable& mt) {
    ParticleStore store;
    const double half_gap = s.wall_target ? s.gap : 0.5 * s.gap;
    auto add = [&](const ImpactBody& b, double z) {
        ParticleInit init;
        init.radius = b.radius;
        init.density = mt.material(b.material).density;
        init.material = b.material;
        init.velocity = b.velocity;
        init.angular_velocity = b.angular_velocity;
        init.position = Vec3(0.0, 0.0, z);
        store.add(init);
    };
    add(s.projectile, s.projectile.radius + half_gap);
    if (!s.wall_target) add(s.target, -s.target.radius - half_gap);
    return store;
}

SimulationSettings impact_settings(const CaseSpec& spec, double dt, int threads, double max_time) {
    const ImpactSpec& s = std::get<ImpactCase>(spec.scenario).impact;
    SimulationSettings ss;
    ss.dt = dt;
    ss.gravity = spec.gravity;
    ss.contact = spec.contact;
    ss.threads = threads;
    ss.max_overlap_ratio = spec.limits.max_overlap_ratio;
    ss.neighbor.skin = spec.neighbor.skin;
    const double reach = 10.0 * (s.projectile.radius + s.target.radius) +
                         2.0 * max_time * (max_contact_speed(s) + spec.gravity.norm() * max_time);
    ss.domain_lo = Vec3::Constant(-reach);
    ss.domain_hi = Vec3::Constant(reach);
    return ss;
}

/// Signed overlap and force of the one contact, from the positions (so gaps are negative too).
ImpactSample sample_contact(const Simulation& sim, const ImpactSpec& s) {
    const ParticleStore& p = sim.particles();
    ImpactSample out;
    out.time = sim.time();
    Vec3 f = Vec3::Zero();
    if (s.wall_target) {
        out.overlap = p.radius[0] - p.position[0].z();
        const BoundaryContactState& c = sim.wall_contact(0, 0);
        out.normal_force = c.normal_force;
        f = c.force;
    } else {
        out.overlap = p.radius[0] + p.radius[1] - (p.position[0] - p.position[1]).norm();
        const auto& nl = sim.neighbors();
        for (std::size_t k = 0; k < nl.size(); ++k) {
            out.normal_force = sim.pair_normal_force()[k];
            f = sim.pair_force(k);
            if (nl.pair_i[k] != p.index_of(0)) f = -f;
        }
    }
    Vec3 n = s.wall_target ? Vec3::UnitZ() : Vec3((p.position[0] - p.position[1]).normalized());
    out.tangential_force = (f - f.dot(n) * n).norm();
    return out;
}

/// Steps until the spheres separate (or max_time), recording the series, the peaks and the contact's
/// duration (its start and end interpolated to the zero crossings of the overlap).
void run_to_separation(Simulation& sim, const ImpactSpec& s, double max_time, ImpactResult& res) {
    ImpactSample prev = sample_contact(sim, s);
    if (s.time_series) res.series.push_back(prev);
    bool in_contact = prev.overlap > 0.0;
    double t_start = in_contact ? 0.0 : -1.0;
    if (prev.overlap == 0.0) t_start = 0.0;
    while (sim.time() < max_time) {
        sim.step();
        ImpactSample cur = sample_contact(sim, s);
        if (s.time_series && sim.step_count() % static_cast<std::uint64_t>(s.series_every) == 0)
            res.series.push_back(cur);
        res.max_overlap = std::max(res.max_overlap, cur.overlap);
        res.max_normal_force = std::max(res.max_normal_force, cur.normal_force);
        if (!in_contact && cur.overlap > 0.0) {
            in_contact = true;
            if (t_start < 0.0)
                t_start = prev.time + (cur.time - prev.time) * (-prev.overlap) / (cur.overlap - prev.overlap);
        } else if (in_contact && cur.overlap <= 0.0) {
            const double t_end =
                prev.time + (cur.time - prev.time) * prev.overlap / (prev.overlap - cur.overlap);
            res.contact_duration = t_end - std::max(t_start, 0.0);
            res.separated = true;
            break;
        }
        prev = cur;
    }
}

/// The spheres' velocities after the run and the normal coefficient of restitution.
void record_rebound(const Simulation& sim, const ImpactSpec& s, ImpactResult& res) {
    const Vec3 v_rel0 = s.projectile.velocity - (s.wall_target ? Vec3::Zero() : s.target.velocity);
    const ParticleStore& p = sim.particles();
    const std::size_t i0 = p.index_of(0);
    res.rebound_velocity = p.velocity[i0];
    res.rebound_angular_velocity = p.angular_velocity[i0];
    Vec3 v_rel1 = res.rebound_velocity;
    if (!s.wall_target) {
        const std::size_t i1 = p.index_of(1);
        res.target_rebound_velocity = p.velocity[i1];
        res.target_rebound_angular_velocity = p.angular_velocity[i1];
        v_rel1 -= res.target_rebound_velocity;
    }
    res.restitution_normal = v_rel0.z() != 0.0 ? -v_rel1.z() / v_rel0.z() : 0.0;
    res.steps = sim.step_count();
}

}  // namespace

ImpactResult run_impact(const CaseSpec& spec, const MaterialTable& mt, double dt, int threads) {
    const ImpactSpec& s = std::get<ImpactCase>(spec.scenario).impact;
    const ImpactPair pair = impact_pair(spec, mt);
    ImpactResult res;
    res.dt = dt;
    res.hertz = hertz_prediction(pair);
    const MaterialIndex other = s.wall_target ? s.wall_material : s.target.material;
    res.elastic = std::holds_alternative<HertzMindlin>(spec.contact) &&
                  mt.pair(s.projectile.material, other).restitution == 1.0;
    const double t_c_est =
        contact_duration(spec.contact, pair.effective_mass, pair.effective_radius,
                         impact_coefficients(spec, mt), std::max(pair.approach_speed, 1e-12));
    const double gap_time = pair.approach_speed > 0.0 ? s.gap / pair.approach_speed : 0.0;
    const double max_time = spec.time.max_time.value_or(gap_time + 20.0 * t_c_est);

    Simulation sim(impact_spheres(s, mt), mt, impact_settings(spec, dt, threads, max_time));
    if (s.wall_target) {
        PlaneWall w;
        w.name = "target";
        w.normal = Vec3::UnitZ();
        w.material = s.wall_material;
        sim.add_wall(w);
    }
    sim.refresh_forces();  // initialises the contact state sampled below
    run_to_separation(sim, s, max_time, res);
    record_rebound(sim, s, res);
    return res;
}

}  // namespace ob
