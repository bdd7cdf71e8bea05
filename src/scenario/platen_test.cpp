#include "scenario/platen_test.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ob {

namespace {

Vec3 loading_axis(PlatenTest test) { return test == PlatenTest::brazilian ? Vec3::UnitX() : Vec3::UnitZ(); }

/// The two directions normal to the loading axis.
std::pair<int, int> lateral_axes(PlatenTest test) {
    return test == PlatenTest::brazilian ? std::pair{1, 2} : std::pair{0, 1};
}

/// Extent of the particles along `axis`: min(x.a - r), max(x.a + r).
std::pair<double, double> extent(const ParticleStore& p, const Vec3& axis) {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (std::size_t k = 0; k < p.size(); ++k) {
        const double s = p.position[k].dot(axis);
        lo = std::min(lo, s - p.radius[k]);
        hi = std::max(hi, s + p.radius[k]);
    }
    return {lo, hi};
}

/// The specimen strain gauges: least-squares strains of the middle third's particles (by their first
/// axial coordinate), u_c = eps_c (x0_c - mean_c), for the three axes.
class MidStrains {
public:
    MidStrains(const ParticleStore& p, const Vec3& axis, int axis_index) : m_axis(axis_index) {
        const auto [lo, hi] = extent(p, axis);
        const double third = (hi - lo) / 3.0;
        m_x0.assign(p.size(), Vec3::Zero());
        m_mid.assign(p.size(), 0);
        std::size_t n = 0;
        for (std::size_t k = 0; k < p.size(); ++k) {
            const ParticleId id = p.id[k];
            m_x0[id] = p.position[k];
            const double s = p.position[k].dot(axis);
            if (s >= lo + third && s <= hi - third) {
                m_mid[id] = 1;
                m_mean += p.position[k];
                ++n;
            }
        }
        if (n > 0) m_mean /= static_cast<double>(n);
        for (std::size_t id = 0; id < m_x0.size(); ++id)
            if (m_mid[id]) m_norm += (m_x0[id] - m_mean).cwiseAbs2();
    }
    /// Normal strains along x, y, z (> 0 stretching) of the current positions.
    Vec3 strains(const ParticleStore& p) const {
        Vec3 num = Vec3::Zero();
        for (std::size_t k = 0; k < p.size(); ++k) {
            const ParticleId id = p.id[k];
            if (!m_mid[id]) continue;
            num += (p.position[k] - m_x0[id]).cwiseProduct(m_x0[id] - m_mean);
        }
        Vec3 e = Vec3::Zero();
        for (int c = 0; c < 3; ++c) e[c] = m_norm[c] > 0.0 ? num[c] / m_norm[c] : 0.0;
        return e;
    }
    int axis() const { return m_axis; }

private:
    int m_axis;
    std::vector<Vec3> m_x0;  // by id
    std::vector<std::uint8_t> m_mid;
    Vec3 m_mean = Vec3::Zero();
    Vec3 m_norm = Vec3::Zero();
};

/// Linear interpolation of member `f` of the rows at the first crossing of `level` by the stress.
template <class F>
double at_stress(const std::vector<PlatenCurvePoint>& c, std::size_t until, double level, F f) {
    for (std::size_t i = 1; i <= until && i < c.size(); ++i)
        if (c[i].stress >= level) {
            const double ds = c[i].stress - c[i - 1].stress;
            const double w = ds > 0.0 ? (level - c[i - 1].stress) / ds : 1.0;
            return f(c[i - 1]) + w * (f(c[i]) - f(c[i - 1]));
        }
    return f(c[std::min(until, c.size() - 1)]);
}

}  // namespace

PlatenGeometry platen_geometry(PlatenTest test, const Envelope& envelope, const ParticleStore& particles) {
    PlatenGeometry g;
    g.axis = loading_axis(test);
    const auto [lo, hi] = extent(particles, g.axis);
    g.gap = hi - lo;
    g.volume = envelope.volume();
    if (test == PlatenTest::brazilian) {
        if (envelope.shape != Envelope::Shape::cylinder)
            throw std::invalid_argument("the Brazilian test needs a disc (specimen shape = \"cylinder\")");
        g.diameter = envelope.size.x();
        g.thickness = envelope.size.z();
    } else {
        if (envelope.shape == Envelope::Shape::cylinder)
            g.area = pi / 4.0 * envelope.size.x() * envelope.size.x();
        else if (envelope.shape == Envelope::Shape::prism)
            g.area = envelope.size.x() * envelope.size.y();
        else
            throw std::invalid_argument("uniaxial compression needs a cylinder or a prism specimen");
    }
    return g;
}

TimeStepReport platen_test_time_step(const BuiltSpecimen& specimen, const MaterialTable& materials,
                                     const PlatenTestSpec& spec, const Envelope& envelope,
                                     const TimeStepSettings& criteria, const ContactLaw& law) {
    const PlatenGeometry g = platen_geometry(spec.test, envelope, specimen.particles);
    return wall_press_time_step(specimen, materials, spec.platen_material, spec.strain_rate * g.gap, criteria,
                                law);
}

void reduce_platen_curve(PlatenTestResult& r, PlatenTest test) {
    const std::vector<PlatenCurvePoint>& c = r.curve;
    if (c.empty()) return;
    std::size_t ip = 0;
    for (std::size_t i = 0; i < c.size(); ++i)
        if (c[i].stress > c[ip].stress) ip = i;
    r.peak_stress = c[ip].stress;
    r.peak_force = 0.5 * (c[ip].force_top + c[ip].force_bottom);
    r.strain_at_peak = c[ip].strain;
    if (test != PlatenTest::uniaxial_compression || !(r.peak_stress > 0.0)) return;
    const double half = 0.5 * r.peak_stress;
    const double eps = at_stress(c, ip, half, [](const PlatenCurvePoint& p) { return p.strain; });
    const double ax = at_stress(c, ip, half, [](const PlatenCurvePoint& p) { return p.axial_strain_mid; });
    const double lat = at_stress(c, ip, half, [](const PlatenCurvePoint& p) { return p.lateral_strain_mid; });
    r.youngs_modulus = eps > 0.0 ? half / eps : 0.0;
    r.youngs_modulus_mid = ax > 0.0 ? half / ax : 0.0;
    r.poisson_ratio = ax > 0.0 ? lat / ax : 0.0;
    if (r.bulk_density > 0.0 && r.youngs_modulus > 0.0) {
        r.wave_speed = std::sqrt(r.youngs_modulus / r.bulk_density);
        r.speed_ratio = r.platen_speed / r.wave_speed;
    }
}

namespace {

/// The engine's settings for the test: the specimen's box grown by its size and 1 m on every side as the
/// domain (fragments the failure throws off the free surface fly at metres per second while the test runs
/// on; a particle beyond it has blown up).
SimulationSettings platen_settings(const PlatenTestSetup& setup, const ParticleStore& p0) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo;
    for (std::size_t k = 0; k < p0.size(); ++k) {
        lo = lo.cwiseMin(p0.position[k] - Vec3::Constant(p0.radius[k]));
        hi = hi.cwiseMax(p0.position[k] + Vec3::Constant(p0.radius[k]));
    }
    const Vec3 size = (hi - lo) + Vec3::Constant(1.0);
    SimulationSettings s;
    s.dt = setup.dt;
    s.contact = setup.contact;
    s.bond = setup.bond_law;
    s.threads = setup.threads;
    s.domain_lo = lo - size;
    s.domain_hi = hi + size;
    s.max_overlap_ratio = setup.max_overlap_ratio;
    s.neighbor.skin = setup.neighbor_skin;
    s.bonded_contact = setup.bonded_contact;
    return s;
}

/// The curve's rows: platen forces and stress, the mid-specimen strains, the bonds broken by mode so far.
class CurveSampler {
public:
    CurveSampler(const PlatenTestSpec& spec, const PlatenGeometry& g, double platen_speed,
                 const ParticleStore& p0)
        : m_spec(spec), m_geometry(g), m_speed(platen_speed),
          m_axis_index(spec.test == PlatenTest::brazilian ? 0 : 2), m_lateral(lateral_axes(spec.test)),
          m_gauges(p0, g.axis, m_axis_index) {}

    PlatenCurvePoint sample(const Simulation& sim) {
        const ParticleStore& p = sim.particles();
        const Vec3& axis = m_geometry.axis;
        PlatenCurvePoint c;
        c.time = sim.time();
        c.travel = m_speed * sim.time();
        c.strain = c.travel / m_geometry.gap;
        for (std::size_t k = 0; k < p.size(); ++k) {
            c.force_bottom += sim.wall_contact(0, k).force.dot(axis);
            c.force_top -= sim.wall_contact(1, k).force.dot(axis);
        }
        const double f = 0.5 * (c.force_top + c.force_bottom);
        c.stress = m_spec.test == PlatenTest::brazilian
                       ? 2.0 * f / (pi * m_geometry.diameter * m_geometry.thickness)
                       : f / m_geometry.area;
        const Vec3 e = m_gauges.strains(p);
        c.axial_strain_mid = -e[m_axis_index];
        c.lateral_strain_mid = 0.5 * (e[m_lateral.first] + e[m_lateral.second]);
        c.volumetric_strain = c.axial_strain_mid - 2.0 * c.lateral_strain_mid;
        const std::vector<BondBreakEvent>& log = sim.bonds().breaks;
        for (; m_seen_breaks < log.size(); ++m_seen_breaks) {
            if (log[m_seen_breaks].mode == BondFailure::tension) ++m_tension;
            if (log[m_seen_breaks].mode == BondFailure::shear) ++m_shear;
        }
        c.broken_tension = m_tension;
        c.broken_shear = m_shear;
        return c;
    }

private:
    const PlatenTestSpec& m_spec;
    const PlatenGeometry& m_geometry;
    double m_speed;
    int m_axis_index;
    std::pair<int, int> m_lateral;
    MidStrains m_gauges;
    std::size_t m_seen_breaks = 0;
    std::size_t m_tension = 0, m_shear = 0;
};

/// ParaView frames every `every` of platen strain (none without a writer or with every <= 0), and one at
/// the end.
class FrameSchedule {
public:
    FrameSchedule(const PlatenFrameWriter& writer, double every, double speed, double gap)
        : m_writer(writer), m_every(every), m_speed(speed), m_gap(gap) {}
    void offer(const Simulation& sim, bool last) {
        if (!m_writer || m_every <= 0.0) return;
        const double strain = m_speed * sim.time() / m_gap;
        if (last || strain >= m_next) {
            m_writer(m_index++, sim);
            m_next = (std::floor(strain / m_every + 1e-9) + 1.0) * m_every;
        }
    }

private:
    const PlatenFrameWriter& m_writer;
    double m_every, m_speed, m_gap;
    double m_next = 0.0;
    int m_index = 0;
};

}  // namespace

PlatenTestResult run_platen_test(BuiltSpecimen specimen, MaterialTable materials, const Envelope& envelope,
                                 const PlatenTestSetup& setup, const PlatenFrameWriter& frame) {
    const PlatenTestSpec& spec = setup.test;
    PlatenTestResult r;
    const ParticleStore& p0 = specimen.particles;
    r.geometry = platen_geometry(spec.test, envelope, p0);
    const PlatenGeometry& g = r.geometry;
    const auto [lo_s, hi_s] = extent(p0, g.axis);
    double mass = 0.0;
    for (double m : p0.mass) mass += m;
    r.bulk_density = g.volume > 0.0 ? mass / g.volume : 0.0;
    r.platen_speed = spec.strain_rate * g.gap;
    r.dt = setup.dt;
    r.bonds = specimen.bonds.size();
    CurveSampler sampler(spec, g, r.platen_speed, p0);

    const SimulationSettings settings = platen_settings(setup, p0);  // before the particles move out
    Simulation sim(std::move(specimen.particles), std::move(materials), settings);
    sim.set_bonds(std::move(specimen.bonds));
    sim.add_wall(PlaneWall{.name = "platen_fixed",
                           .point = lo_s * g.axis,
                           .normal = g.axis,
                           .velocity = Vec3::Zero(),
                           .material = spec.platen_material});
    sim.add_wall(PlaneWall{.name = "platen_moving",
                           .point = hi_s * g.axis,
                           .normal = -g.axis,
                           .velocity = -r.platen_speed * g.axis,
                           .material = spec.platen_material});

    const double step_strain = r.platen_speed * setup.dt / g.gap;
    const auto every = static_cast<std::uint64_t>(
        std::max(1.0, std::round(spec.curve_interval_strain / std::max(step_strain, 1e-300))));
    const std::uint64_t max_steps = static_cast<std::uint64_t>(
        std::ceil(std::min(spec.max_strain / step_strain, spec.max_time / setup.dt)));

    sim.refresh_forces();
    r.curve.push_back(sampler.sample(sim));
    FrameSchedule frames(frame, spec.frame_interval_strain, r.platen_speed, g.gap);
    frames.offer(sim, false);
    double peak = 0.0;
    r.end_reason = "max_strain";
    while (sim.step_count() < max_steps) {
        sim.run_steps(std::min(every, max_steps - sim.step_count()));
        r.curve.push_back(sampler.sample(sim));
        const PlatenCurvePoint& c = r.curve.back();
        peak = std::max(peak, c.stress);
        frames.offer(sim, false);
        if (peak > 0.0 && c.stress < spec.stop_load_fraction * peak &&
            c.broken_tension + c.broken_shear > 0) {
            r.reached_stop = true;
            r.end_reason = "post_peak";
            break;
        }
    }
    if (!r.reached_stop && sim.step_count() >= max_steps &&
        spec.max_time / setup.dt < spec.max_strain / step_strain)
        r.end_reason = "max_time";
    frames.offer(sim, true);
    r.steps = sim.step_count();
    r.broken_tension = r.curve.back().broken_tension;
    r.broken_shear = r.curve.back().broken_shear;
    r.state_hash = summarise_wall_press(sim, 0.0).state_hash;
    reduce_platen_curve(r, spec.test);
    return r;
}

}  // namespace ob
