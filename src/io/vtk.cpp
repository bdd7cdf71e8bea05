#include "io/vtk.hpp"

#include "core/types.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ob {

namespace {
void scalars(std::string& out, const std::string& name, const std::string& type, std::size_t n,
             auto&& value) {
    out += fmt::format("        <DataArray type=\"{}\" Name=\"{}\" format=\"ascii\">\n", type, name);
    for (std::size_t k = 0; k < n; ++k) out += fmt::format("{} ", value(k));
    out += "\n        </DataArray>\n";
}
}  // namespace

std::string particles_vtu(const ParticleStore& p, const BondStore* bonds,
                          const std::vector<VtkPointArray>& extra, const std::vector<double>* sigma,
                          const std::vector<double>* tau) {
    const std::size_t n = p.size();
    const std::size_t nb = bonds ? bonds->size() : 0;
    std::string out;
    out +=
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
        "byte_order=\"LittleEndian\">\n";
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
    out +=
        "        <DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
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
    out +=
        "      </CellData>\n      <Cells>\n        <DataArray type=\"Int64\" Name=\"connectivity\" "
        "format=\"ascii\">\n";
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

std::string cylinder_vtu(const GuidedCylinder& c, int segments) {
    const int m = std::max(segments, 3);
    const Vec3 a = c.axis.normalized();
    const Vec3 u = (std::abs(a.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(a).normalized();
    const Vec3 w = a.cross(u);
    std::string out;
    out +=
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
        "byte_order=\"LittleEndian\">\n";
    out += "  <UnstructuredGrid>\n";
    out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", 2 * m, m + 2);
    out += "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (int ring = 0; ring < 2; ++ring)
        for (int k = 0; k < m; ++k) {
            const double phi = 2.0 * pi * k / m;
            const Vec3 x =
                c.base_centre + ring * c.height * a + c.radius * (std::cos(phi) * u + std::sin(phi) * w);
            out += fmt::format("{:.9g} {:.9g} {:.9g}\n", x.x(), x.y(), x.z());
        }
    out += "        </DataArray>\n      </Points>\n      <CellData>\n";
    scalars(out, "axial_velocity", "Float64", static_cast<std::size_t>(m + 2),
            [&](std::size_t) { return fmt::format("{:.9g}", c.velocity); });
    out +=
        "      </CellData>\n      <Cells>\n        <DataArray type=\"Int64\" Name=\"connectivity\" "
        "format=\"ascii\">\n";
    for (int k = m - 1; k >= 0; --k) out += fmt::format("{} ", k);  // face, outward normal -axis
    for (int k = 0; k < m; ++k) out += fmt::format("{} ", m + k);   // top cap
    for (int k = 0; k < m; ++k) out += fmt::format("{} {} {} {} ", k, (k + 1) % m, m + (k + 1) % m, m + k);
    out += "\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    out += fmt::format("{} {} ", m, 2 * m);
    for (int k = 0; k < m; ++k) out += fmt::format("{} ", 2 * m + 4 * (k + 1));
    out += "\n        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    out += "7 7 ";                            // VTK_POLYGON caps
    for (int k = 0; k < m; ++k) out += "9 ";  // VTK_QUAD sides
    out += "\n        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    return out;
}

std::string pvd_collection(const std::vector<PvdEntry>& entries) {
    std::string out =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
    for (const PvdEntry& e : entries)
        out += fmt::format("    <DataSet timestep=\"{:.9g}\" part=\"{}\" file=\"{}\"/>\n", e.time, e.part,
                           e.file);
    out += "  </Collection>\n</VTKFile>\n";
    return out;
}

std::string pvd_collection(const std::vector<std::pair<double, std::string>>& entries) {
    std::vector<PvdEntry> e;
    for (const auto& [t, f] : entries) e.push_back({t, 0, f});
    return pvd_collection(e);
}

}  // namespace ob
