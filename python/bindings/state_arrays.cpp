// orebreak.State: a specimen's or a finished lump's particles and bonds as NumPy arrays. The per-particle
// arrays are read-only views of the stores (no copy), in storage order; `ids` gives each row's stable
// particle id. Arrays the stores do not hold in one piece (the bonds' particle rows, the fragment of each
// row) are built on request from the library's indices.
#include "bindings.hpp"

#include "core/types.hpp"

#include <pybind11/numpy.h>

#include <vector>

namespace ob::python {

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 rows must be three packed doubles");
static_assert(sizeof(Quat) == 4 * sizeof(double), "Quat rows must be four packed doubles");

/// A read-only array over `data` (no copy) that keeps `base` alive.
template <class T>
py::array view(const T* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
               py::handle base) {
    py::array a(py::dtype::of<T>(), std::move(shape), std::move(strides), data, base);
    a.attr("setflags")(py::arg("write") = false);
    return a;
}

template <class T>
py::array column(const std::vector<T>& v, py::handle base) {
    return view(v.data(), {static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))}, base);
}

py::array rows3(const std::vector<Vec3>& v, py::handle base) {
    return view(reinterpret_cast<const double*>(v.data()), {static_cast<py::ssize_t>(v.size()), 3},
                {static_cast<py::ssize_t>(sizeof(Vec3)), static_cast<py::ssize_t>(sizeof(double))}, base);
}

/// A state's fragments: the known ones, else the library's find_fragments (once).
const FragmentSet& fragments_of(State& s) {
    if (s.fragments) return *s.fragments;
    if (!s.found) s.found = std::make_shared<FragmentSet>(find_fragments(*s.particles, *s.bonds));
    return *s.found;
}

}  // namespace

py::object make_state(py::object owner, const ParticleStore& particles, const BondStore& bonds,
                      const FragmentSet* fragments) {
    State s;
    s.owner = std::move(owner);
    s.particles = &particles;
    s.bonds = &bonds;
    s.fragments = fragments;
    return py::cast(std::move(s));
}

namespace {

/// The per-particle arrays: views of the ParticleStore's columns.
void bind_particle_arrays(py::class_<State>& c) {
    c.def("__len__", [](const State& s) { return s.particles->size(); })
        .def_property_readonly(
            "ids", [](py::object self) { return column(self.cast<const State&>().particles->id, self); },
            "(n,) uint32 stable particle ids")
        .def_property_readonly(
            "positions",
            [](py::object self) { return rows3(self.cast<const State&>().particles->position, self); },
            "(n, 3) float64, m")
        .def_property_readonly(
            "velocities",
            [](py::object self) { return rows3(self.cast<const State&>().particles->velocity, self); },
            "(n, 3) float64, m/s")
        .def_property_readonly(
            "angular_velocities",
            [](py::object self) {
                return rows3(self.cast<const State&>().particles->angular_velocity, self);
            },
            "(n, 3) float64, rad/s")
        .def_property_readonly(
            "orientations",
            [](py::object self) {
                const auto& q = self.cast<const State&>().particles->orientation;
                return view(
                    reinterpret_cast<const double*>(q.data()), {static_cast<py::ssize_t>(q.size()), 4},
                    {static_cast<py::ssize_t>(sizeof(Quat)), static_cast<py::ssize_t>(sizeof(double))}, self);
            },
            "(n, 4) float64 unit quaternions (x, y, z, w)")
        .def_property_readonly(
            "radii",
            [](py::object self) { return column(self.cast<const State&>().particles->radius, self); },
            "(n,) float64, m")
        .def_property_readonly(
            "masses", [](py::object self) { return column(self.cast<const State&>().particles->mass, self); },
            "(n,) float64, kg")
        .def_property_readonly(
            "types", [](py::object self) { return column(self.cast<const State&>().particles->type, self); },
            "(n,) uint16 particle type: index into the case's [[particle_types]]")
        .def_property_readonly(
            "materials",
            [](py::object self) { return column(self.cast<const State&>().particles->material, self); },
            "(n,) uint16 material: index into the case's [[materials]]");
}

/// The bonds' particle rows and ids (copies) and intact flags (a view).
void bind_bond_arrays(py::class_<State>& c) {
    c.def_property_readonly(
         "bonds",
         [](const State& s) {
             const BondStore& b = *s.bonds;
             py::array_t<std::int64_t> out({static_cast<py::ssize_t>(b.id_a.size()), py::ssize_t{2}});
             auto o = out.mutable_unchecked<2>();
             for (std::size_t k = 0; k < b.id_a.size(); ++k) {
                 o(k, 0) = static_cast<std::int64_t>(s.particles->index_of(b.id_a[k]));
                 o(k, 1) = static_cast<std::int64_t>(s.particles->index_of(b.id_b[k]));
             }
             return out;
         },
         "(m, 2) int64: each bond's two particles as rows of the per-particle arrays (a copy)")
        .def_property_readonly(
            "bond_ids",
            [](const State& s) {
                const BondStore& b = *s.bonds;
                py::array_t<std::uint32_t> out({static_cast<py::ssize_t>(b.id_a.size()), py::ssize_t{2}});
                auto o = out.mutable_unchecked<2>();
                for (std::size_t k = 0; k < b.id_a.size(); ++k) o(k, 0) = b.id_a[k], o(k, 1) = b.id_b[k];
                return out;
            },
            "(m, 2) uint32: each bond's two particle ids, smaller first (a copy)")
        .def_property_readonly(
            "bond_intact",
            [](py::object self) {
                const auto& intact = self.cast<const State&>().bonds->intact;
                py::array a(py::dtype("bool"), {static_cast<py::ssize_t>(intact.size())}, {py::ssize_t{1}},
                            intact.data(), self);
                a.attr("setflags")(py::arg("write") = false);
                return a;
            },
            "(m,) bool: the bond is intact (a view)");
}

/// Each row's fragment and the fragments themselves (clusters of intact bonds).
void bind_fragment_arrays(py::class_<State>& c) {
    c.def_property_readonly(
         "fragment",
         [](State& s) {
             const FragmentSet& f = fragments_of(s);
             const ParticleStore& p = *s.particles;
             py::array_t<std::uint32_t> out(static_cast<py::ssize_t>(p.size()));
             auto o = out.mutable_unchecked<1>();
             for (std::size_t k = 0; k < p.size(); ++k) o(k) = f.fragment_of[p.id[k]];
             return out;
         },
         "(n,) uint32: the fragment of each row (fragments numbered by their smallest particle id)")
        .def_property_readonly(
            "fragments",
            [](py::object self) -> py::object {
                State& s = self.cast<State&>();
                const FragmentSet& f = fragments_of(s);
                return py::cast(&f, py::return_value_policy::reference_internal, self);
            },
            "the fragments (clusters of intact bonds) of this state");
}

}  // namespace

void bind_state_arrays(py::module_& m) {
    py::class_<State> c(
        m, "State",
        "Particles and bonds as NumPy arrays (SI units). Per-particle arrays are read-only views "
        "in storage order; ids[k] is row k's stable particle id.");
    bind_particle_arrays(c);
    bind_bond_arrays(c);
    bind_fragment_arrays(c);
}

}  // namespace ob::python
