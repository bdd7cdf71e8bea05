// Whole-engine dynamics: free fall, bounce, incline, energy, determinism, hammer, blow-up detection.
#include "engine/simulation.hpp"

#include <gtest/gtest.h>

using namespace ob;

namespace {

// Free fall: velocity Verlet integrates a constant force exactly, so x(t) = x0 + 1/2 g t^2 to rounding.
TEST(Dynamics, FreeFallIsExact) {
    ParticleStore p;
    p.add({.position = Vec3(0, 0, 1), .radius = 0.01, .density = 2500});
    Material m{.name = "m", .density = 2500, .youngs_modulus = 1e9, .poisson_ratio = 0.3, .restitution = 0.5, .friction = 0.5};
    SimulationSettings s;
    s.dt = 1e-4;
    s.gravity = Vec3(0, 0, -9.81);
    Simulation sim(p, MaterialTable({m}, {}, NormalDamping::no_tension), s);
    sim.run_steps(1000);
    const double t = sim.time();
    EXPECT_NEAR(sim.particles().position[0].z(), 1.0 - 0.5 * 9.81 * t * t, 1e-12);
    EXPECT_NEAR(sim.particles().velocity[0].z(), -9.81 * t, 1e-12);
}

}  // namespace
