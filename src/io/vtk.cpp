#include "io/vtk.hpp"

#include <fmt/format.h>

namespace ob {

namespace {
void scalars(std::string& out, const std::string& name, const std::string& type, std::size_t n, auto&& value) {
    out += fmt::format("        <DataArray type=\"{}\" Name=\"{}\" format=\"ascii\">\n", type, name);
    for (std::size_t k = 0; k < n; ++k) out += fmt::format("{} ", value(k));
    out += "\n        </DataArray>\n";
}
}  // namespace

std::string particles_vtu(const ParticleStore& p, const BondStore* bonds, const std::vector<VtkPointArray>& extra,
                          const std::vector<double>* sigma, const std::vector<double>* tau) {
    const std::size_t n = p.size();
    const std::size_t nb = bonds ? bonds->size() : 0;
    std::string out;
    out += "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
    out += "  <UnstructuredGrid>\n";
    out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n, n + nb);
    out += "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k)
        out += fmt::format("{:.9g} {:.9g} {:.9g}\n", p.position[k].x(), p.position[k].y(), p.position[k].z());
    out += "        </DataArray>\n      </Points>\n      <PointData Scalars=\"radius\">\n";
    scalars(out, "radius", "Float64", n, [&](std::size_t k) { return fmt::format("{:.9g}", p.radius[k]); });
    scalars(out, "id", "Int64", n, [&](std::size_t k) { return std::to_string(p.id[k]); });
    scalars(out, "type", "Int32", n, [&](std::size_t k) { return std::to_string(p.type[k]); });
    scalars(out, "material", "Int32", n, [&](std::size_t k) { return std::to_string(p.material[k]); });
    out += "        <DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k)
        out += fmt::format("{:.6g} {:.6g} {:.6g}\n", p.velocity[k].x(), p.velocity[k].y(), p.velocity[k].z());
    out += "        </DataArray>\n";
    for (const VtkPointArray& a : extra)
        scalars(out, a.name, "Float64", n, [&](std::size_t k) { return fmt::format("{:.9g}", a.values[k]); });
    out += "      </PointData>\n      <CellData>\n";
    // Cells: one vertex per particle, then one line per bond.
    scalars(out, "is_bond", "Int32", n + nb, [&](std::size_t k) { return k < n ? "0" : "1"; });
    scalars(out, "intact", "Int32", n + nb,
            [&](std::size_t k) { return k < n ? std::string("0") : std::to_string(bonds->intact[k - n]); });
    scalars(out, "tensile_stress", "Float64", n + nb, [&](std::size_t k) {
        return k < n || !sigma ? std::string("0") : fmt::format("{:.6g}", (*sigma)[k - n]);
    });
    scalars(out, "shear_stress", "Float64", n + nb, [&](std::size_t k) {
        return k < n || !tau ? std::string("0") : fmt::format("{:.6g}", (*tau)[k - n]);
    });
    out += "      </CellData>\n      <Cells>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) out += fmt::format("{} ", k);
    for (std::size_t k = 0; k < nb; ++k)
        out += fmt::format("{} {} ", p.index_of(bonds->id_a[k]), p.index_of(bonds->id_b[k]));
    out += "\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) out += fmt::format("{} ", k + 1);
    for (std::size_t k = 0; k < nb; ++k) out += fmt::format("{} ", n + 2 * (k + 1));
    out += "\n        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) out += "1 ";   // VTK_VERTEX
    for (std::size_t k = 0; k < nb; ++k) out += "3 ";  // VTK_LINE
    out += "\n        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    return out;
}

std::string pvd_collection(const std::vector<std::pair<double, std::string>>& entries) {
    std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
    for (const auto& [t, f] : entries)
        out += fmt::format("    <DataSet timestep=\"{:.9g}\" part=\"0\" file=\"{}\"/>\n", t, f);
    out += "  </Collection>\n</VTKFile>\n";
    return out;
}

}  // namespace ob
