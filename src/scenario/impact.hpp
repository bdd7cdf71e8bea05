#pragma once
// Scenario `impact`: one collision of two spheres, or of a sphere with a plane wall, measured the way
// the Chung & Ooi (2011) benchmarks report it.
#include "integrate/time_step.hpp"
#include "physics/material.hpp"
#include "scenario/case_spec.hpp"

#include <vector>

namespace ob {

struct ImpactSample {
    double time = 0.0;              ///< s
    double overlap = 0.0;           ///< m (signed: < 0 is a gap)
    double normal_force = 0.0;      ///< N
    double tangential_force = 0.0;  ///< |F_t| (N)
};

/// Closed-form elastic Hertz impact for the pair's E*, R*, m* and normal approach speed.
struct HertzPrediction {
    double max_overlap = 0.0;       ///< (15 m* v^2 / (16 E* sqrt(R*)))^{2/5}
    double max_normal_force = 0.0;  ///< 4/3 E* sqrt(R*) d_max^{3/2}
    double contact_duration = 0.0;  ///< 2.9432751 d_max / v
};

struct ImpactResult {
    double contact_duration = 0.0;  ///< s, zero crossings of the overlap interpolated
    double max_overlap = 0.0;       ///< m
    double max_normal_force = 0.0;  ///< N
    double restitution_normal = 0.0;
    Vec3 rebound_velocity = Vec3::Zero();          ///< projectile after the impact (m/s)
    Vec3 rebound_angular_velocity = Vec3::Zero();  ///< rad/s
    Vec3 target_rebound_velocity = Vec3::Zero();
    Vec3 target_rebound_angular_velocity = Vec3::Zero();
    bool separated = false;
    std::uint64_t steps = 0;
    double dt = 0.0;
    HertzPrediction hertz;
    bool elastic =
        false;  ///< Hertz's law and restitution 1 for the pair: the Hertz prediction applies exactly
    std::vector<ImpactSample> series;
};

/// The pair's effective properties, as the contact law sees them.
struct ImpactPair {
    double effective_youngs = 0.0;
    double effective_radius = 0.0;
    double effective_mass = 0.0;
    double approach_speed = 0.0;  ///< normal relative speed (m/s)
};
ImpactPair impact_pair(const CaseSpec& spec, const MaterialTable& materials);
HertzPrediction hertz_prediction(const ImpactPair& pair);

/// All time-step criteria for the case.
TimeStepReport impact_time_step(const CaseSpec& spec, const MaterialTable& materials);

/// Runs the collision with step dt until the bodies separate (or time.max_time_s).
ImpactResult run_impact(const CaseSpec& spec, const MaterialTable& materials, double dt, int threads);

}  // namespace ob
