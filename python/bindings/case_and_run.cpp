// load_case -> Case, run / resume -> RunResult (runner/run_case.hpp: the same function `orebreak run`
// calls), and the results' types: a test's pooled PSD and t-family, each lump's numbers, final state and
// fragments. The run releases the GIL; the progress callable is called with it held.
#include "bindings.hpp"

#include "io/config_names.hpp"
#include "io/specimen_config.hpp"
#include "io/specimen_io.hpp"
#include "runner/run_case.hpp"
#include "scenario/specimen_build.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <omp.h>

#include <sstream>
#include <stdexcept>

namespace ob::python {

namespace {

/// A run's outcome with what it printed.
struct RunResult {
    RunOutcome outcome;
    std::string report;  ///< what `orebreak run` prints on stdout
    std::string notes;   ///< and on stderr
};

/// Thrown through the library when the progress callable raised; the Python error is raised after.
struct ProgressRaised : std::runtime_error {
    ProgressRaised() : std::runtime_error("the progress callable raised an exception") {}
};

/// Items of `items` (held by `owner`) as a list of references that keep `owner` alive.
template <class T>
py::list references(const std::vector<T>& items, py::handle owner) {
    py::list l;
    for (const T& x : items) l.append(py::cast(&x, py::return_value_policy::reference_internal, owner));
    return l;
}

int threads_or_default(const std::optional<int>& threads) {
    // The command line's default: OMP_NUM_THREADS if set, else the number of processors.
    return threads ? *threads : omp_get_max_threads();
}

/// Runs `body(options)` (run_case or resume_run) with the GIL released, `progress` (if not None) told of
/// each lump as `progress(test_index, LumpProgress)`.
RunResult run_with(RunOptions options, const py::object& progress,
                   const std::function<RunOutcome(const RunOptions&, std::ostream&, std::ostream&)>& body) {
    std::optional<py::error_already_set> raised;  // destroyed with the GIL held
    options.display_progress = false;
    if (!progress.is_none())
        options.progress = [&](std::size_t test, const LumpProgress& lp) {
            py::gil_scoped_acquire gil;
            try {
                progress(test, lp);
            } catch (py::error_already_set& e) {
                raised = std::move(e);
                throw ProgressRaised();
            }
        };
    std::ostringstream out, err;
    RunResult r;
    try {
        py::gil_scoped_release release;
        r.outcome = body(options, out, err);
    } catch (const ProgressRaised&) {
        throw *raised;
    }
    r.report = out.str();
    r.notes = err.str();
    return r;
}

/// The drop-weight part of a case; for another scenario its defaults (the properties read as for an empty
/// drop-weight part).
DropWeightCase drop_weight_part(const LoadedCase& c) {
    if (const auto* dw = std::get_if<DropWeightCase>(&c.spec.scenario)) return *dw;
    return {};
}

void bind_loaded_case(py::module_& m) {
    py::class_<LoadedCase>(m, "Case", "A validated case file (load_case)")
        .def_readonly("file", &LoadedCase::file)
        .def_readonly("overrides", &LoadedCase::overrides, "the overrides as key.path=value")
        .def_property_readonly(
            "scenario", [](const LoadedCase& c) { return std::string(scenario_name(scenario_of(c.spec))); })
        .def_property_readonly("replicates",
                               [](const LoadedCase& c) { return drop_weight_part(c).drop_weight.replicates; })
        .def_property_readonly(
            "test_labels",
            [](const LoadedCase& c) {
                std::vector<std::string> v;
                for (const DropWeightTest& t : drop_weight_part(c).drop_weight.tests) v.push_back(t.label);
                return v;
            },
            "drop_weight: each test's energy as written (kWh/t)")
        .def_property_readonly(
            "sieves", [](const LoadedCase& c) { return to_array(drop_weight_part(c).drop_weight.sieves); },
            "drop_weight: the sieves, m, descending")
        .def_property_readonly(
            "original_size",
            [](const LoadedCase& c) { return drop_weight_part(c).drop_weight.original_size; },
            "drop_weight: the original size for t10, m")
        .def_property_readonly("measured_psd_csv",
                               [](const LoadedCase& c) { return drop_weight_part(c).measured_psd_csv; })
        .def_property_readonly(
            "resolved_toml", [](const LoadedCase& c) { return resolved_drop_weight_case(c.spec); },
            "drop_weight: every value the run uses, as config.resolved.toml records it");
    m.def(
        "_load_case",
        [](const std::string& file, const std::vector<std::string>& overrides) {
            return load_case_file(file, overrides);
        },
        py::arg("path"), py::arg("overrides"));
}

void bind_specimen(py::module_& m) {
    py::class_<CheckedSpecimen>(m, "Specimen",
                                "A packed and bonded specimen, checked as orebreak specimen checks it")
        .def_property_readonly("state",
                               [](py::object self) {
                                   const Specimen& s = self.cast<const CheckedSpecimen&>().specimen;
                                   return make_state(self, s.particles, s.bonds, nullptr);
                               })
        .def_property_readonly(
            "counts", [](const CheckedSpecimen& c) { return c.specimen.counts; }, "particles per basic type")
        .def_property_readonly(
            "particle_density", [](const CheckedSpecimen& c) { return c.specimen.particle_density; },
            "kg/m^3")
        .def_property_readonly(
            "envelope_volume", [](const CheckedSpecimen& c) { return c.specimen.envelope.volume(); }, "m^3")
        .def_property_readonly(
            "mass", [](const CheckedSpecimen& c) { return c.stats.mass; }, "kg")
        .def_property_readonly("coordination_number",
                               [](const CheckedSpecimen& c) { return c.stats.coordination_number; })
        .def_property_readonly("max_overlap_ratio",
                               [](const CheckedSpecimen& c) { return c.stats.max_overlap_ratio; })
        .def_property_readonly("mean_overlap_ratio",
                               [](const CheckedSpecimen& c) { return c.stats.mean_overlap_ratio; })
        .def_readonly("build_seconds", &CheckedSpecimen::seconds);
    m.def("_build_case_specimen", [](const LoadedCase& c, std::optional<int> threads) {
        const CaseSpec& s = c.spec;
        const SpecimenRecipe* recipe = specimen_recipe(s);
        if (!recipe)
            throw std::invalid_argument(c.file + ": scenario " + std::string(scenario_name(scenario_of(s))) +
                                        " builds no specimen from [specimen]");
        const int n = threads_or_default(threads);
        return without_gil([&] {
            const MaterialTable mt(s.materials, s.material_pairs,
                                   s.normal_damping);  // as the run builds lumps
            return build_checked_specimen(c.file, recipe->specimen, recipe->types, mt, recipe->bond_rules, n);
        });
    });
    m.def("_build_specimen_file",
          [](const std::string& file, const std::vector<std::string>& overrides, std::optional<int> threads) {
              const SpecimenCase c = load_specimen_case(file, overrides);
              const int n = threads_or_default(threads);
              return without_gil([&] {
                  const MaterialTable mt(c.materials, c.material_pairs,
                                         NormalDamping::no_tension);  // as orebreak specimen
                  return build_checked_specimen(file, c.specimen, c.types, mt, c.bonds.rules, n);
              });
          });
    m.def(
        "read_specimen",
        [](const std::filesystem::path& dir, const LoadedCase& c) {
            const MaterialTable mt(c.spec.materials, c.spec.material_pairs, c.spec.normal_damping);
            CheckedSpecimen r;
            r.specimen = read_prebuilt_specimen(dir, mt);
            r.stats = specimen_stats(r.specimen.particles, r.specimen.bonds);
            return r;
        },
        py::arg("dir"), py::arg("case"),
        "reads an `orebreak specimen` directory (materials named as in the case)");
}

void bind_lump(py::module_& m) {
    py::class_<LumpProgress>(m, "LumpProgress", "A running lump's progress")
        .def_readonly("replicate", &LumpProgress::replicate)
        .def_readonly("time", &LumpProgress::time, "s simulated")
        .def_readonly("steps", &LumpProgress::steps)
        .def_readonly("bonds_broken", &LumpProgress::bonds_broken)
        .def_readonly("wall_seconds", &LumpProgress::wall_seconds)
        .def_readonly("finished", &LumpProgress::finished);

    py::class_<DropWeightRun>(m, "Lump",
                              "One lump's impact: set-up, end, energies and final state (SI units)")
        .def_readonly("specimen_mass", &DropWeightRun::specimen_mass, "kg")
        .def_readonly("lump_size", &DropWeightRun::lump_size, "m")
        .def_readonly("drop_height", &DropWeightRun::drop_height, "m")
        .def_readonly("impact_speed", &DropWeightRun::impact_speed, "m/s")
        .def_readonly("specific_energy", &DropWeightRun::specific_energy,
                      "J/kg (input energy / specimen mass)")
        .def_readonly("strength_factor", &DropWeightRun::strength_factor)
        .def_readonly("steps", &DropWeightRun::steps)
        .def_readonly("simulated_time", &DropWeightRun::simulated_time, "s")
        .def_readonly("wall_seconds", &DropWeightRun::wall_seconds)
        .def_readonly("dt", &DropWeightRun::dt, "s, the set-up step")
        .def_readonly("bonds_formed", &DropWeightRun::bonds_formed)
        .def_readonly("bonds_broken", &DropWeightRun::bonds_broken)
        .def_readonly("failure", &DropWeightRun::failure)
        .def_property_readonly("end_reason",
                               [](const DropWeightRun& r) { return std::string(impact_end_name(r.end)); })
        .def_property_readonly("end_criterion_met", &DropWeightRun::end_criterion_met)
        .def_property_readonly(
            "input_energy", [](const DropWeightRun& r) { return r.energy.input; }, "J")
        .def_property_readonly(
            "delivered_energy", [](const DropWeightRun& r) { return r.energy.delivered; }, "J")
        .def_property_readonly(
            "state_hash", [](const DropWeightRun& r) { return state_hash(r.particles); },
            "summary.json's final_state_hash")
        .def_property_readonly(
            "state",
            [](py::object self) {
                const DropWeightRun& r = self.cast<const DropWeightRun&>();
                return make_state(self, r.particles, r.bonds, &r.fragments);
            },
            "the final particles and bonds, with their fragments")
        .def_property_readonly(
            "fragment_sizes", [](const DropWeightRun& r) { return to_array(r.fragment_sizes); },
            "m, per fragment, by the case's size measure")
        .def_property_readonly(
            "hammer",
            [](const DropWeightRun& r) {
                std::vector<double> t, h, v, f, dt;
                std::vector<std::uint64_t> b;
                for (const HammerSample& s : r.series) {
                    t.push_back(s.time), h.push_back(s.height), v.push_back(s.velocity), f.push_back(s.force);
                    b.push_back(s.bonds_broken), dt.push_back(s.dt);
                }
                py::dict d;
                d["time"] = to_array(t), d["height"] = to_array(h), d["velocity"] = to_array(v);
                d["force"] = to_array(f), d["bonds_broken"] = to_array(b), d["dt"] = to_array(dt);
                return d;
            },
            "the hammer's time series: time s, face height m, velocity m/s, force N, bonds broken, dt s");
}

void bind_results(py::module_& m) {
    py::class_<DropWeightResult>(m, "TestResult", "One test (energy) of a drop_weight run")
        .def_property_readonly(
            "label", [](const DropWeightResult& r) { return r.test.label; }, "kWh/t as written")
        .def_property_readonly(
            "hammer_mass", [](const DropWeightResult& r) { return r.test.hammer_mass; }, "kg")
        .def_property_readonly(
            "specific_energy", [](const DropWeightResult& r) { return r.test.specific_energy; },
            "J/kg as given (None when a drop height was)")
        .def_readonly("pooled", &DropWeightResult::pooled, "the PSD of all lumps' fragments")
        .def_readonly("per_replicate", &DropWeightResult::per_replicate)
        .def_readonly("t_family", &DropWeightResult::t, "of the pooled PSD")
        .def_property_readonly("lumps", [](py::object self) {
            return references(self.cast<const DropWeightResult&>().runs, self);
        });

    py::class_<ImpactResult>(m, "ImpactResult", "An impact case's result (SI units)")
        .def_readonly("contact_duration", &ImpactResult::contact_duration)
        .def_readonly("max_overlap", &ImpactResult::max_overlap)
        .def_readonly("max_normal_force", &ImpactResult::max_normal_force)
        .def_readonly("restitution_normal", &ImpactResult::restitution_normal)
        .def_property_readonly("rebound_velocity",
                               [](const ImpactResult& r) {
                                   return std::vector<double>{r.rebound_velocity.x(), r.rebound_velocity.y(),
                                                              r.rebound_velocity.z()};
                               })
        .def_readonly("separated", &ImpactResult::separated)
        .def_readonly("steps", &ImpactResult::steps)
        .def_readonly("dt", &ImpactResult::dt);

    py::class_<RunResult>(m, "RunResult", "A finished run: its directory, what it printed and its results")
        .def_property_readonly("dir", [](const RunResult& r) { return r.outcome.dir; })
        .def_property_readonly(
            "scenario", [](const RunResult& r) { return std::string(scenario_name(r.outcome.scenario)); })
        .def_property_readonly("exit_code", [](const RunResult& r) { return r.outcome.exit_code; })
        .def_readonly("report", &RunResult::report)
        .def_readonly("notes", &RunResult::notes)
        .def_property_readonly(
            "tests",
            [](py::object self) {
                return references(self.cast<const RunResult&>().outcome.drop_weight, self);
            },
            "drop_weight: one TestResult per test")
        .def_property_readonly("impact", [](py::object self) -> py::object {
            const RunResult& r = self.cast<const RunResult&>();
            if (!r.outcome.impact) return py::none();
            return py::cast(&*r.outcome.impact, py::return_value_policy::reference_internal, self);
        });
}

void bind_run(py::module_& m) {
    m.def("_run",
          [](const LoadedCase& c, const std::string& out_dir, bool overwrite, std::optional<int> threads,
             std::optional<std::uint64_t> stop_after_steps, const py::object& progress) {
              RunOptions o;
              o.out_dir = out_dir;
              o.overwrite = overwrite;
              o.threads = threads_or_default(threads);
              o.stop_after_steps = stop_after_steps;
              return run_with(o, progress, [&](const RunOptions& opt, std::ostream& out, std::ostream& err) {
                  return run_case(c, opt, out, err);
              });
          });
    m.def("_resume", [](const std::filesystem::path& dir, std::optional<int> threads,
                        std::optional<std::uint64_t> stop_after_steps, const py::object& progress) {
        RunOptions o;
        o.threads = threads_or_default(threads);
        o.stop_after_steps = stop_after_steps;
        return run_with(o, progress, [&](const RunOptions& opt, std::ostream& out, std::ostream& err) {
            return resume_run(dir, opt, out, err);
        });
    });
}

}  // namespace

void bind_case_and_run(py::module_& m) {
    bind_loaded_case(m);
    bind_specimen(m);
    bind_lump(m);
    bind_results(m);
    bind_run(m);
}

}  // namespace ob::python
