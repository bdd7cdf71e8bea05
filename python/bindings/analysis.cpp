// The analysis functions (src/analysis/) and their result types, with NumPy arrays for the per-item
// values. Units as in the library: lengths m, masses kg, energies J/kg, percentages %, except fit_ab's
// kWh/t and t/kWh (analysis/breakage_fit.hpp).
#include "bindings.hpp"

#include "analysis/breakage_fit.hpp"
#include "analysis/fragment_size.hpp"
#include "analysis/psd.hpp"
#include "analysis/score.hpp"
#include "analysis/size_selection.hpp"
#include "core/error.hpp"
#include "io/csv.hpp"
#include "io/psd_csv.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <vector>

namespace ob::python {

namespace {

py::array_t<double> to_rows3(const std::vector<Vec3>& v) {
    py::array_t<double> out({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
    auto o = out.mutable_unchecked<2>();
    for (std::size_t k = 0; k < v.size(); ++k)
        for (int c = 0; c < 3; ++c) o(k, c) = v[k][c];
    return out;
}

std::vector<Vec3> from_rows3(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
    if (a.ndim() != 2 || a.shape(1) != 3) throw py::value_error("centres must be an (n, 3) array");
    auto r = a.unchecked<2>();
    std::vector<Vec3> v(static_cast<std::size_t>(a.shape(0)));
    for (std::size_t k = 0; k < v.size(); ++k) v[k] = Vec3(r(k, 0), r(k, 1), r(k, 2));
    return v;
}

/// Sets the attributes named by `kwargs` on `self` (keyword construction of a plain record).
void set_fields(py::object self, const py::kwargs& kwargs) {
    for (auto item : kwargs) {
        if (!py::hasattr(self, item.first))
            throw py::type_error("no field " + py::str(item.first).cast<std::string>());
        py::setattr(self, item.first, item.second);
    }
}

void bind_fragments(py::module_& m) {
    py::class_<FragmentSet>(m, "Fragments",
                            "Clusters of particles joined by intact bonds, numbered by their smallest id")
        .def("__len__", [](const FragmentSet& f) { return f.fragments.size(); })
        .def_property_readonly(
            "fragment_of", [](const FragmentSet& f) { return to_array(f.fragment_of); },
            "(n,) uint32: the fragment of each particle, indexed by particle id")
        .def_property_readonly(
            "masses",
            [](const FragmentSet& f) {
                std::vector<double> v;
                for (const Fragment& x : f.fragments) v.push_back(x.mass);
                return to_array(v);
            },
            "(k,) float64, kg")
        .def_property_readonly(
            "particle_counts",
            [](const FragmentSet& f) {
                std::vector<std::uint64_t> v;
                for (const Fragment& x : f.fragments) v.push_back(x.particle_count);
                return to_array(v);
            },
            "(k,) uint64")
        .def_property_readonly(
            "centroids",
            [](const FragmentSet& f) {
                std::vector<Vec3> v;
                for (const Fragment& x : f.fragments) v.push_back(x.centroid);
                return to_rows3(v);
            },
            "(k, 3) float64 mass-weighted centres, m")
        .def(
            "particles",
            [](const FragmentSet& f, std::size_t k) {
                if (k >= f.fragments.size()) throw py::index_error("no such fragment");
                return to_array(f.fragments[k].particles);
            },
            py::arg("fragment"), "the particle ids of one fragment, ascending");

    py::enum_<SizeMeasure>(m, "SizeMeasure", "How a fragment's size is measured (analysis/fragment_size.hpp)")
        .value("sieve", SizeMeasure::sieve)
        .value("obb_intermediate", SizeMeasure::obb_intermediate)
        .value("equivalent_volume", SizeMeasure::equivalent_volume)
        .value("feret_max", SizeMeasure::feret_max);

    m.def(
        "fragments",
        [](const State& s) { return without_gil([&] { return find_fragments(*s.particles, *s.bonds); }); },
        py::arg("state"), "the fragments of a state (union-find over its intact bonds)");
    m.def(
        "fragment_sizes",
        [](const State& s, const FragmentSet& f, SizeMeasure measure) {
            if (f.fragment_of.size() != s.particles->size())
                throw py::value_error("these fragments are not of this state (their particle counts differ)");
            return to_array(without_gil([&] { return fragment_sizes(*s.particles, f, measure); }));
        },
        py::arg("state"), py::arg("fragments"), py::arg("measure") = SizeMeasure::sieve,
        "the size of each fragment, m (sieve size by default)");
    m.def(
        "sieve_size",
        [](const py::array_t<double, py::array::c_style | py::array::forcecast>& centres,
           const std::vector<double>& radii) { return sieve_size(from_rows3(centres), radii); },
        py::arg("centres"), py::arg("radii"),
        "the sieve size of one sphere union (centres (n, 3) m, radii m), m");
}

void bind_psd(py::module_& m) {
    py::class_<Psd>(m, "Psd", "A size distribution by sieving: classes are the sieves, then the pan")
        .def_property_readonly(
            "aperture", [](const Psd& p) { return to_array(p.aperture); }, "sieves, m, descending")
        .def_property_readonly(
            "retained_mass", [](const Psd& p) { return to_array(p.retained_mass); }, "kg per class")
        .def_property_readonly(
            "retained_pct", [](const Psd& p) { return to_array(p.retained_pct); }, "% per class")
        .def_property_readonly(
            "passing_pct", [](const Psd& p) { return to_array(p.passing_pct); }, "% passing each sieve")
        .def_readonly("total_mass", &Psd::total_mass, "kg")
        .def_readonly("largest_size", &Psd::largest_size, "m")
        .def_readonly("fragment_count", &Psd::fragment_count);
    py::class_<TFamily>(m, "TFamily", "t_n = % passing original size / n (None below the finest sieve)")
        .def_readonly("t2", &TFamily::t2)
        .def_readonly("t4", &TFamily::t4)
        .def_readonly("t10", &TFamily::t10)
        .def_readonly("t25", &TFamily::t25)
        .def_readonly("t50", &TFamily::t50)
        .def_readonly("t75", &TFamily::t75);

    m.def(
        "sieve",
        [](const std::vector<double>& sizes, const std::vector<double>& masses,
           const std::vector<double>& apertures) {
            if (sizes.size() != masses.size()) throw py::value_error("sizes and masses differ in length");
            std::vector<SizedMass> f(sizes.size());
            for (std::size_t k = 0; k < f.size(); ++k) f[k] = {sizes[k], masses[k]};
            return sieve_fragments(f, apertures);
        },
        py::arg("sizes"), py::arg("masses"), py::arg("apertures"),
        "sieves fragments (sizes m, masses kg) on apertures (m, descending)");
    m.def("percent_passing", &percent_passing, py::arg("psd"), py::arg("size"),
          "% passing size (m), or None");
    m.def("t_n", &t_n, py::arg("psd"), py::arg("original_size"), py::arg("n"),
          "% passing original_size / n (m)");
    m.def("t_family", &t_family, py::arg("psd"), py::arg("original_size"), "t2 .. t75 for original_size (m)");
    m.def("dwt_sieve_series", &dwt_sieve_series, "the seed paper's Table 2 sieves, m, descending");
    m.def("fraction_original_size", &fraction_original_size, py::arg("upper"), py::arg("lower"),
          "the original size of a DWT fraction, sqrt(upper lower), m");
}

/// A table built in Python has the shape the library's readers guarantee (one % per sieve and the pan),
/// so that the library reads no class that is not there.
const PsdTable& checked(const PsdTable& t) {
    for (const PsdSeries& s : t.series)
        if (s.retained_pct.size() != t.aperture.size() + 1 ||
            (!s.retained_mass.empty() && s.retained_mass.size() != t.aperture.size() + 1))
            throw py::value_error("series " + s.label + ": one value per sieve and the pan (" +
                                  std::to_string(t.aperture.size() + 1) + ") is needed");
    return t;
}

void bind_scores(py::module_& m) {
    py::class_<PsdSeries>(m, "PsdSeries", "One specific energy's distribution in a table")
        .def(py::init([](py::kwargs kw) {
            PsdSeries s;
            py::object o = py::cast(s);
            set_fields(o, kw);
            return o.cast<PsdSeries>();
        }))
        .def_readwrite("energy", &PsdSeries::energy, "J/kg (1 kWh/t = 3600 J/kg)")
        .def_readwrite("label", &PsdSeries::label, "the energy as written (kWh/t)")
        .def_readwrite("column", &PsdSeries::column)
        .def_readwrite("retained_pct", &PsdSeries::retained_pct, "% per class: the sieves, then the pan")
        .def_readwrite("retained_mass", &PsdSeries::retained_mass, "kg per class (may be empty)");
    py::class_<PsdTable>(m, "PsdTable", "A size-distribution table (measured or simulated)")
        .def(py::init([](py::kwargs kw) {
            PsdTable t;
            py::object o = py::cast(t);
            set_fields(o, kw);
            return o.cast<PsdTable>();
        }))
        .def_readwrite("source", &PsdTable::source)
        .def_readwrite("aperture", &PsdTable::aperture, "sieves, m, descending (the pan follows)")
        .def_readwrite("series", &PsdTable::series);
    py::class_<ClassComparison>(m, "ClassComparison")
        .def_readonly("aperture", &ClassComparison::aperture, "m (0: the class below the last sieve)")
        .def_readonly("measured", &ClassComparison::measured, "%")
        .def_readonly("simulated", &ClassComparison::simulated, "%")
        .def_readonly("abs_diff", &ClassComparison::abs_diff, "percentage points");
    py::class_<EnergyScore>(m, "EnergyScore", "A simulated distribution scored against the measured one")
        .def_readonly("energy", &EnergyScore::energy, "J/kg")
        .def_readonly("label", &EnergyScore::label)
        .def_readonly("paper_classes", &EnergyScore::paper_classes)
        .def_readonly("paper_score", &EnergyScore::paper_score, "percentage points (the paper's 8 classes)")
        .def_readonly("all_classes_score", &EnergyScore::all_classes_score, "percentage points, or None")
        .def_readonly("passing_score", &EnergyScore::passing_score, "percentage points, or None")
        .def_readonly("measured_classes", &EnergyScore::measured_classes)
        .def_readonly("simulated_lacks", &EnergyScore::simulated_lacks, "m");
    m.def(
        "read_psd_csv", [](const std::filesystem::path& path) { return read_psd_csv(path.string()); },
        py::arg("path"), "reads a size-distribution CSV (shared/data format, or a run's psd.csv)");
    m.def(
        "score_psd",
        [](const PsdTable& measured, const PsdTable& simulated) {
            return score_psd(checked(measured), checked(simulated));
        },
        py::arg("measured"), py::arg("simulated"),
        "scores each simulated series against the measured one of its energy (paper and passing scores)");
    m.def(
        "psd_from_table",
        [](const PsdTable& table, std::size_t series) { return psd_from_table(checked(table), series); },
        py::arg("table"), py::arg("series"), "a Psd from series `series` of a table (for t_n / t_family)");
}

void bind_breakage_fit(py::module_& m) {
    py::class_<AbFit>(m, "AbFit", "t10 = A (1 - exp(-b Ecs)) fitted (A in %, b in t/kWh)")
        .def_readonly("A", &AbFit::A)
        .def_readonly("b", &AbFit::b)
        .def_readonly("Ab", &AbFit::Ab)
        .def_readonly("A_at_bound", &AbFit::A_at_bound)
        .def_readonly("se_A", &AbFit::se_A)
        .def_readonly("se_b", &AbFit::se_b)
        .def_readonly("se_Ab", &AbFit::se_Ab)
        .def_readonly("correlation_Ab", &AbFit::correlation_Ab)
        .def_readonly("dof", &AbFit::dof)
        .def_readonly("rss", &AbFit::rss)
        .def_readonly("residual_sd", &AbFit::residual_sd)
        .def_readonly("fitted", &AbFit::fitted)
        .def_readonly("residual", &AbFit::residual);
    m.def(
        "fit_ab",
        [](const std::vector<double>& ecs, const std::vector<double>& t10, double a_max) {
            if (ecs.size() != t10.size()) throw py::value_error("ecs and t10 differ in length");
            std::vector<T10Point> p(ecs.size());
            for (std::size_t k = 0; k < p.size(); ++k) p[k] = {ecs[k], t10[k]};
            return fit_ab(p, a_max);
        },
        py::arg("ecs"), py::arg("t10"), py::arg("a_max") = 100.0,
        "fits A and b to (Ecs kWh/t, t10 %) points");
    m.def("t10_model", &t10_model, py::arg("A"), py::arg("b"), py::arg("ecs"), "A (1 - exp(-b ecs)), %");
}

void bind_size_selection(py::module_& m) {
    py::class_<SizeSelectionSpec>(m, "SizeSelectionSpec",
                                  "What select_sizes searches (lengths m, volume m^3)")
        .def(py::init([](py::kwargs kw) {
            py::object o = py::cast(SizeSelectionSpec{});
            set_fields(o, kw);
            return o.cast<SizeSelectionSpec>();
        }))
        .def_readwrite("sieves", &SizeSelectionSpec::sieves)
        .def_readwrite("candidates", &SizeSelectionSpec::candidates)
        .def_readwrite("tolerance", &SizeSelectionSpec::tolerance)
        .def_readwrite("min_sizes", &SizeSelectionSpec::min_sizes)
        .def_readwrite("max_sizes", &SizeSelectionSpec::max_sizes)
        .def_readwrite("every_size_in_every_sieve", &SizeSelectionSpec::every_size_in_every_sieve)
        .def_readwrite("specimen_volume", &SizeSelectionSpec::specimen_volume)
        .def_readwrite("fill_fraction", &SizeSelectionSpec::fill_fraction);
    py::class_<SieveCombination>(m, "SieveCombination")
        .def_readonly("sieve", &SieveCombination::sieve)
        .def_readonly("k", &SieveCombination::k)
        .def_readonly("sum", &SieveCombination::sum)
        .def_readonly("error", &SieveCombination::error)
        .def_readonly("particles", &SieveCombination::particles);
    py::class_<SizeSet>(m, "SizeSet")
        .def_readonly("diameters", &SizeSet::diameters)
        .def_readonly("rows", &SizeSet::rows)
        .def_readonly("particles_for_specimen", &SizeSet::particles_for_specimen)
        .def_readonly("max_abs_error", &SizeSet::max_abs_error)
        .def_readonly("mean_abs_error", &SizeSet::mean_abs_error)
        .def_readonly("total_k", &SizeSet::total_k);
    py::class_<SizeSelection>(m, "SizeSelection")
        .def_readonly("valid", &SizeSelection::valid, "the valid sets, best first")
        .def_readonly("sets_tried", &SizeSelection::sets_tried);
    m.def(
        "select_sizes",
        [](const SizeSelectionSpec& s) { return without_gil([&] { return select_sizes(s); }); },
        py::arg("spec"),
        "ranks the sets of basic diameters that reproduce every sieve (the paper's section 4.1)");
    m.def("diameter_grid", &diameter_grid, py::arg("first"), py::arg("last"), py::arg("step"),
          py::arg("below"));
    m.def(
        "sieves_above", [](const std::vector<double>& s, double cut) { return sieves_above(s, cut); },
        py::arg("sieves"), py::arg("cut"));
}

void bind_tables(py::module_& m) {
    m.def(
        "_read_csv",
        [](const std::filesystem::path& path) {
            const CsvTable t = CsvTable::read(path.string());
            py::dict columns;
            for (const std::string& name : t.header()) {
                try {
                    std::vector<double> v(t.rows());
                    for (std::size_t r = 0; r < t.rows(); ++r) v[r] = t.number(r, name);
                    columns[py::str(name)] = to_array(v);
                } catch (const InputError&) {  // a text column
                    std::vector<std::string> v(t.rows());
                    for (std::size_t r = 0; r < t.rows(); ++r) v[r] = t.text(r, name);
                    columns[py::str(name)] = v;
                }
            }
            return columns;
        },
        py::arg("path"),
        "a CSV file (io/csv.hpp) as {column: float64 array, or a list of str for text columns}");
}

}  // namespace

void bind_analysis(py::module_& m) {
    bind_tables(m);
    bind_fragments(m);
    bind_psd(m);
    bind_scores(m);
    bind_breakage_fit(m);
    bind_size_selection(m);
}

}  // namespace ob::python
