#include "physics/material.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ob {

double damping_ratio_from_restitution(double restitution) {
    if (restitution >= 1.0) return 0.0;
    const double l = std::log(restitution);
    return -l / std::sqrt(l * l + pi * pi);
}

namespace {

std::optional<double> mix(const Material& a, const Material& b, std::optional<double> Material::*field) {
    const auto& va = a.*field;
    const auto& vb = b.*field;
    // Halves first: the mean of two finite values stays finite (the same bits as (a + b) / 2 otherwise).
    if (va && vb) return 0.5 * *va + 0.5 * *vb;
    if (va && b.rigid) return va;
    if (vb && a.rigid) return vb;
    return std::nullopt;
}

}  // namespace

MaterialTable::MaterialTable(std::vector<Material> materials,
                             const std::vector<MaterialPairOverride>& overrides, NormalDamping damping)
    : m_materials(std::move(materials)), m_n(m_materials.size()), m_damping(damping) {
    m_pairs.resize(m_n * m_n);
    // The no-tension mapping needs a small ODE solve; pairs often share e, so solve each e once.
    std::vector<std::pair<double, double>> solved;
    auto ratio = [&](double e) {
        for (const auto& [ev, b] : solved)
            if (ev == e) return b;
        const double b = hertz_damping_ratio(e, damping);
        solved.emplace_back(e, b);
        return b;
    };
    for (std::size_t a = 0; a < m_n; ++a) {
        for (std::size_t b = 0; b < m_n; ++b) {
            const Material& ma = m_materials[a];
            const Material& mb = m_materials[b];
            PairCoefficients c;
            double inv_e = 0.0;
            double inv_g = 0.0;
            if (!ma.rigid) {
                inv_e += (1.0 - ma.poisson_ratio * ma.poisson_ratio) / ma.youngs_modulus;
                inv_g += (2.0 - ma.poisson_ratio) / ma.shear_modulus();
            }
            if (!mb.rigid) {
                inv_e += (1.0 - mb.poisson_ratio * mb.poisson_ratio) / mb.youngs_modulus;
                inv_g += (2.0 - mb.poisson_ratio) / mb.shear_modulus();
            }
            const double inf = std::numeric_limits<double>::infinity();
            c.effective_youngs = inv_e > 0.0 ? 1.0 / inv_e : inf;
            c.effective_shear = inv_g > 0.0 ? 1.0 / inv_g : inf;

            std::optional<double> e = mix(ma, mb, &Material::restitution);
            std::optional<double> mu = mix(ma, mb, &Material::friction);
            std::optional<double> mur = mix(ma, mb, &Material::rolling_friction);
            for (const auto& o : overrides) {
                const bool match = (o.a == a && o.b == b) || (o.a == b && o.b == a);
                if (!match) continue;
                if (o.restitution) e = o.restitution;
                if (o.friction) mu = o.friction;
                if (o.rolling_friction) mur = o.rolling_friction;
            }
            const double pa = ma.rigid ? 0.0 : ma.contact_yield_pressure;
            const double pb = mb.rigid ? 0.0 : mb.contact_yield_pressure;
            c.yield_pressure = pa > 0.0 && pb > 0.0 ? std::min(pa, pb) : std::max(pa, pb);
            const std::string pair_name = "'" + ma.name + "'-'" + mb.name + "'";
            if (ma.rigid && mb.rigid) {
                // Two rigid boundaries never interact; no coefficients are needed.
                c.restitution = e.value_or(1.0);
                c.damping_ratio = 0.0;
                c.friction = mu.value_or(0.0);
                c.rolling_friction = mur.value_or(0.0);
                m_pairs[a * m_n + b] = c;
                continue;
            }
            if (!e) throw std::invalid_argument("no restitution for material pair " + pair_name);
            if (!mu) throw std::invalid_argument("no friction for material pair " + pair_name);
            c.restitution = *e;
            c.damping_ratio = ratio(*e);
            c.linear_damping_ratio = damping_ratio_from_restitution(*e);
            c.friction = *mu;
            c.rolling_friction = mur.value_or(0.0);
            m_pairs[a * m_n + b] = c;
        }
    }
}

std::optional<MaterialIndex> MaterialTable::find(const std::string& name) const {
    for (std::size_t k = 0; k < m_materials.size(); ++k)
        if (m_materials[k].name == name) return static_cast<MaterialIndex>(k);
    return std::nullopt;
}

}  // namespace ob
