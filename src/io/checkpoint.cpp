#include "io/checkpoint.hpp"

#include "core/error.hpp"
#include "io/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <type_traits>
#include <unistd.h>

namespace ob {

namespace {

constexpr char magic[8] = {'O', 'B', 'C', 'K', 'P', 'T', '\r', '\n'};
constexpr std::uint32_t kind_run = 1;
constexpr std::uint32_t kind_finished_impact = 2;
constexpr std::size_t header_size = 8 + 4 + 4 + 8 + 8;

// The serialisers below list every field of these types; a field added to one of them must be added
// there too (the 1-vs-resumed bit-identity test would fail otherwise, this makes it fail at compile time).
static_assert(sizeof(ContactHistory) == 7 * sizeof(double), "ContactHistory changed: update serialize()");
static_assert(sizeof(BondParameters) == 6 * sizeof(double), "BondParameters changed: update serialize()");
static_assert(sizeof(BondState) == 11 * sizeof(double), "BondState changed: update serialize()");
static_assert(sizeof(BoundaryContactState) == 5 * sizeof(double),
              "BoundaryContactState changed: update serialize()");
static_assert(sizeof(EnergyLedger) == 12 * sizeof(double), "EnergyLedger changed: update serialize()");
static_assert(sizeof(EnergyAccount) == 9 * sizeof(double), "EnergyAccount changed: update serialize()");

// ---- archives: one field list per type (serialize) drives both writing and reading ----

class Writer {
public:
    static constexpr bool reading = false;
    template <class T>
    void operator()(const T& v);
    std::string take() { return std::move(m_out); }

private:
    template <class T>
    void raw(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        char b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        m_out.append(b, sizeof(T));
    }
    std::string m_out;
};

class Reader {
public:
    static constexpr bool reading = true;
    Reader(std::string_view data, std::string file) : m_data(data), m_file(std::move(file)) {}
    template <class T>
    void operator()(T& v);
    bool at_end() const { return m_pos == m_data.size(); }
    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(m_file, 0, "",
                         "corrupt checkpoint: " + what + "; resume from another checkpoint or rerun");
    }

private:
    template <class T>
    void raw(T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        if (m_data.size() - m_pos < sizeof(T)) fail("the data ends early");
        std::memcpy(&v, m_data.data() + m_pos, sizeof(T));
        m_pos += sizeof(T);
    }
    /// A count of elements of at least `min_bytes` each: larger than what is left means corrupt.
    std::size_t count(std::size_t min_bytes) {
        std::uint64_t n = 0;
        raw(n);
        if (n > (m_data.size() - m_pos) / std::max<std::size_t>(min_bytes, 1))
            fail("a length exceeds the data");
        return static_cast<std::size_t>(n);
    }
    std::string_view m_data;
    std::string m_file;
    std::size_t m_pos = 0;
};

template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};
template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};
template <class T>
struct is_pair : std::false_type {};
template <class A, class B>
struct is_pair<std::pair<A, B>> : std::true_type {};

// Field lists of the composite types (declared first: the archives call them by ADL).
template <class Ar>
void serialize(Ar& ar, ContactHistory& h);
template <class Ar>
void serialize(Ar& ar, BoundaryContactState& s);
template <class Ar>
void serialize(Ar& ar, PlaneWall& w);
template <class Ar>
void serialize(Ar& ar, GuidedCylinder& c);
template <class Ar>
void serialize(Ar& ar, BondParameters& p);
template <class Ar>
void serialize(Ar& ar, BondState& s);
template <class Ar>
void serialize(Ar& ar, BondBreakEvent& e);
template <class Ar>
void serialize(Ar& ar, CrushEvent& e);
template <class Ar>
void serialize(Ar& ar, EnergyLedger& e);
template <class Ar>
void serialize(Ar& ar, EnergyAccount& e);
template <class Ar>
void serialize(Ar& ar, HammerSample& h);

template <class T>
void Writer::operator()(const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
        raw(static_cast<std::uint8_t>(v ? 1 : 0));
    } else if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) {
        raw(v);
    } else if constexpr (std::is_same_v<T, std::string>) {
        raw(static_cast<std::uint64_t>(v.size()));
        m_out.append(v);
    } else if constexpr (std::is_same_v<T, Vec3>) {
        for (int c = 0; c < 3; ++c) raw(v[c]);
    } else if constexpr (std::is_same_v<T, Quat>) {
        raw(v.w()), raw(v.x()), raw(v.y()), raw(v.z());
    } else if constexpr (is_vector<T>::value) {
        raw(static_cast<std::uint64_t>(v.size()));
        for (const auto& x : v) (*this)(x);
    } else if constexpr (is_optional<T>::value) {
        (*this)(v.has_value());
        if (v) (*this)(*v);
    } else if constexpr (is_pair<T>::value) {
        (*this)(v.first);
        (*this)(v.second);
    } else {
        serialize(*this, const_cast<T&>(v));  // the writer only reads
    }
}

template <class T>
void Reader::operator()(T& v) {
    if constexpr (std::is_same_v<T, bool>) {
        std::uint8_t b = 0;
        raw(b);
        if (b > 1) fail("a flag is neither 0 nor 1");
        v = b != 0;
    } else if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) {
        raw(v);
    } else if constexpr (std::is_same_v<T, std::string>) {
        const std::size_t n = count(1);
        v.assign(m_data.data() + m_pos, n);
        m_pos += n;
    } else if constexpr (std::is_same_v<T, Vec3>) {
        for (int c = 0; c < 3; ++c) raw(v[c]);
    } else if constexpr (std::is_same_v<T, Quat>) {
        double w, x, y, z;
        raw(w), raw(x), raw(y), raw(z);
        v = Quat(w, x, y, z);
    } else if constexpr (is_vector<T>::value) {
        v.clear();
        v.resize(count(1));
        for (auto& x : v) (*this)(x);
    } else if constexpr (is_optional<T>::value) {
        bool has = false;
        (*this)(has);
        v.reset();
        if (has) {
            v.emplace();
            (*this)(*v);
        }
    } else if constexpr (is_pair<T>::value) {
        (*this)(v.first);
        (*this)(v.second);
    } else {
        serialize(*this, v);
    }
}

template <class Ar>
void serialize(Ar& ar, HammerSample& h) {
    ar(h.time), ar(h.height), ar(h.velocity), ar(h.force), ar(h.bonds_broken), ar(h.dt);
}
template <class Ar>
void serialize(Ar& ar, ContactHistory& h) {
    ar(h.tangential), ar(h.rolling), ar(h.max_overlap);
}
template <class Ar>
void serialize(Ar& ar, BoundaryContactState& s) {
    ar(s.overlap), ar(s.normal_force), ar(s.force);
}
template <class Ar>
void serialize(Ar& ar, PlaneWall& w) {
    ar(w.name), ar(w.point), ar(w.normal), ar(w.velocity), ar(w.material);
}
template <class Ar>
void serialize(Ar& ar, GuidedCylinder& c) {
    ar(c.base_centre), ar(c.axis), ar(c.radius), ar(c.height), ar(c.mass), ar(c.velocity), ar(c.material);
}
template <class Ar>
void serialize(Ar& ar, BondParameters& p) {
    ar(p.radius), ar(p.normal_stiffness), ar(p.shear_stiffness), ar(p.tensile_strength), ar(p.shear_strength),
        ar(p.damping_ratio);
}
template <class Ar>
void serialize(Ar& ar, BondState& s) {
    ar(s.normal_force), ar(s.shear_force), ar(s.twisting_moment), ar(s.bending_moment), ar(s.normal);
}
template <class Ar>
void serialize(Ar& ar, BondBreakEvent& e) {
    ar(e.time), ar(e.step), ar(e.bond), ar(e.id_a), ar(e.id_b), ar(e.mode), ar(e.tensile_stress),
        ar(e.shear_stress), ar(e.energy_released), ar(e.position);
}
template <class Ar>
void serialize(Ar& ar, EnergyLedger& e) {
    ar(e.kinetic_translational), ar(e.kinetic_rotational), ar(e.gravitational), ar(e.contact_elastic),
        ar(e.hammer_kinetic), ar(e.bond_elastic), ar(e.dissipated_contact), ar(e.dissipated_bond),
        ar(e.dissipated_local), ar(e.bond_energy_released), ar(e.boundary_work), ar(e.crushed_energy);
}
template <class Ar>
void serialize(Ar& ar, CrushEvent& e) {
    ar(e.time), ar(e.step), ar(e.id), ar(e.force), ar(e.diameter);
}
template <class Ar>
void serialize(Ar& ar, EnergyAccount& e) {
    ar(e.input), ar(e.delivered), ar(e.bond_released), ar(e.contact_dissipated), ar(e.bond_dissipated),
        ar(e.kinetic_left), ar(e.elastic_left), ar(e.crushed), ar(e.closure);
}

template <class Ar>
void particles(Ar& ar, ParticleStore& p) {
    ar(p.id), ar(p.position), ar(p.velocity), ar(p.angular_velocity), ar(p.orientation), ar(p.force),
        ar(p.torque), ar(p.radius), ar(p.mass), ar(p.inertia), ar(p.inv_mass), ar(p.inv_inertia),
        ar(p.material), ar(p.dof_lock), ar(p.type);
    if constexpr (Ar::reading) {
        try {
            p.reindex();
        } catch (const std::invalid_argument& e) {
            ar.fail(e.what());
        }
    }
}

/// The bonds' own fields; the derived index is rebuilt by whoever installs them (BondStore::index).
template <class Ar>
void bonds(Ar& ar, BondStore& b) {
    // The histories are written one bond after another (the layout of the file does not follow the store's
    // groups of four).
    std::vector<BondState> state;
    if constexpr (!Ar::reading)
        for (std::size_t k = 0; k < b.size(); ++k) state.push_back(b.state(k));
    ar(b.id_a), ar(b.id_b), ar(b.params), ar(state), ar(b.intact), ar(b.failure), ar(b.broken_time),
        ar(b.breaks);
    if constexpr (Ar::reading) {
        const std::size_t n = b.id_a.size();
        if (b.id_b.size() != n || b.params.size() != n || state.size() != n || b.intact.size() != n ||
            b.failure.size() != n || b.broken_time.size() != n)
            ar.fail("bond arrays of different lengths");
        b.state_groups.assign((n + lane_count - 1) / lane_count, BondLanes<F64x4>{});
        for (std::size_t k = 0; k < n; ++k) b.set_state(k, state[k]);
    }
}

template <class Ar>
void neighbors(Ar& ar, VerletListState& s) {
    ar(s.pair_i), ar(s.pair_j), ar(s.history), ar(s.i_begin), ar(s.j_begin), ar(s.j_pairs),
        ar(s.position_at_build), ar(s.id_i_at_build), ar(s.id_j_at_build), ar(s.skin), ar(s.margin),
        ar(s.built);
    std::uint64_t builds = s.builds;
    ar(builds);
    s.builds = static_cast<std::size_t>(builds);
}

template <class Ar>
void simulation(Ar& ar, SimulationState& s) {
    particles(ar, s.particles);
    ar(s.walls), ar(s.hammer);
    bonds(ar, s.bonds);
    neighbors(ar, s.neighbors);
    ar(s.time), ar(s.steps), ar(s.wall_history), ar(s.wall_state), ar(s.hammer_history), ar(s.hammer_state),
        ar(s.boundary_touching), ar(s.boundary_energy), ar(s.hammer_axial), ar(s.hammer_axial_force),
        ar(s.hammer_acceleration), ar(s.velocity_end), ar(s.angular_velocity_end), ar(s.pair_force),
        ar(s.pair_torque_i), ar(s.pair_torque_j), ar(s.pair_overlap), ar(s.pair_normal_force),
        ar(s.pair_energy), ar(s.bond_force), ar(s.bond_torque_i), ar(s.bond_torque_j), ar(s.bond_sigma),
        ar(s.bond_tau), ar(s.dissipated_contact), ar(s.dissipated_bond), ar(s.dissipated_local),
        ar(s.bond_released), ar(s.boundary_work), ar(s.crushing_force), ar(s.remnant_ratio), ar(s.dust),
        ar(s.dust_diameter), ar(s.crushes), ar(s.crushed_energy);
}

/// A run's own values (set-up, end, energy account, frames) and its particles and bonds; the analysis
/// (break counts, fragments) is recomputed by analyse_drop_weight_run.
template <class Ar>
void run_values(Ar& ar, DropWeightRun& r) {
    std::uint64_t formed = r.bonds_formed, flaw_planes = r.flaw_planes, flaw_bonds = r.flaw_bonds;
    ar(r.specimen_mass), ar(r.lump_size), ar(r.drop_height), ar(r.impact_speed), ar(r.specific_energy),
        ar(r.strength_factor), ar(r.pose_face), ar(r.pose_turn), ar(r.hammer_start_height), ar(r.dt),
        ar(r.min_dt), ar(r.bond_omega_squared), ar(r.neighbor_skin), ar(r.max_particle_speed),
        ar(r.max_particle_speed_time), ar(r.max_particle_energy), ar(r.deepest_overlap_ratio), ar(r.steps),
        ar(r.neighbor_list_builds), ar(r.simulated_time), ar(r.wall_seconds), ar(r.end), ar(r.failure),
        ar(r.energy), ar(formed), ar(flaw_planes), ar(flaw_bonds), ar(r.prebuilt), ar(r.series), ar(r.frames);
    LumpShape& sh = r.shape;
    ar(sh.polyhedron), ar(sh.faces), ar(sh.stable_facets), ar(sh.elongation), ar(sh.flatness),
        ar(sh.semi_axis_a), ar(sh.semi_axis_b), ar(sh.semi_axis_c), ar(sh.sieve_size), ar(sh.volume);
    r.bonds_formed = static_cast<std::size_t>(formed);
    r.flaw_planes = static_cast<std::size_t>(flaw_planes);
    r.flaw_bonds = static_cast<std::size_t>(flaw_bonds);
    particles(ar, r.particles);
    bonds(ar, r.bonds);
    ar(r.crushable), ar(r.crushes);
}

template <class Ar>
void loop_state(Ar& ar, DropWeightLoopState& l) {
    ar(l.touched), ar(l.next_frame), ar(l.next_sample), ar(l.dt), ar(l.moving_at), ar(l.e0), ar(l.hammer_e0);
}

template <class Ar>
void checkpoint(Ar& ar, DropWeightCheckpoint& c) {
    CheckpointCase& s = c.source;
    ar(s.case_file), ar(s.case_path), ar(s.case_text), ar(s.overrides), ar(s.resolved), ar(s.fingerprint);
    ar(c.total_steps), ar(c.test), ar(c.replicate);
    std::uint64_t nf = c.finished.size();
    ar(nf);
    if constexpr (Ar::reading) {
        if (nf > 1000000) ar.fail("implausible number of finished impacts");
        c.finished.resize(static_cast<std::size_t>(nf));
    }
    for (FinishedImpactRef& f : c.finished) ar(f.test), ar(f.replicate), ar(f.file), ar(f.checksum);
    bool has_current = c.current.has_value();
    ar(has_current);
    if constexpr (Ar::reading) {
        if (has_current) c.current.emplace();
    }
    if (has_current) {
        DropWeightImpactState& cur = *c.current;
        run_values(ar, cur.run);
        ar(cur.hammer_start);
        loop_state(ar, cur.loop);
        simulation(ar, cur.simulation);
    }
}

std::string wrap(std::uint32_t kind, const std::string& payload) {
    std::string out(magic, sizeof magic);
    auto put = [&](auto v) {
        char b[sizeof v];
        std::memcpy(b, &v, sizeof v);
        out.append(b, sizeof v);
    };
    put(checkpoint_format_version);
    put(kind);
    put(static_cast<std::uint64_t>(payload.size()));
    put(fnv1a64(payload));
    out += payload;
    return out;
}

/// The payload of a file whose header checks out; InputError naming `file` otherwise.
std::string_view unwrap(std::string_view bytes, std::uint32_t kind, const std::string& file) {
    auto bad = [&](const std::string& why) -> InputError { return InputError(file, 0, "", why); };
    if (bytes.size() < sizeof magic || std::memcmp(bytes.data(), magic, sizeof magic) != 0)
        throw bad("not an orebreak checkpoint (no OBCKPT header)");
    if (bytes.size() < header_size) throw bad("truncated checkpoint (the header is incomplete)");
    auto get = [&](std::size_t at, auto& v) { std::memcpy(&v, bytes.data() + at, sizeof v); };
    std::uint32_t version = 0, k = 0;
    std::uint64_t size = 0, sum = 0;
    get(8, version);
    get(12, k);
    get(16, size);
    get(24, sum);
    if (version != checkpoint_format_version)
        throw bad("checkpoint format version " + std::to_string(version) + "; this orebreak reads version " +
                  std::to_string(checkpoint_format_version) + " (resume with the orebreak that wrote it)");
    if (k != kind)
        throw bad(k == kind_run || k == kind_finished_impact
                      ? "a checkpoint of another kind than expected"
                      : "unknown checkpoint kind " + std::to_string(k));
    if (bytes.size() - header_size < size)
        throw bad("truncated checkpoint: " + std::to_string(bytes.size() - header_size) + " of " +
                  std::to_string(size) + " payload bytes");
    if (bytes.size() - header_size > size) throw bad("corrupt checkpoint: bytes after the payload");
    const std::string_view payload = bytes.substr(header_size);
    if (fnv1a64(payload) != sum) throw bad("corrupt checkpoint: the checksum does not match its contents");
    return payload;
}

void sync_directory(const std::filesystem::path& dir) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;  // best effort: the files themselves are synced
    ::fsync(fd);
    ::close(fd);
}

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) {
    std::uint64_t h = 1469598103934665603ULL;
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 1099511628211ULL;
    }
    return h;
}

std::string encode_checkpoint(const DropWeightCheckpoint& c) {
    Writer w;
    checkpoint(w, const_cast<DropWeightCheckpoint&>(c));  // the writer only reads
    return wrap(kind_run, w.take());
}

DropWeightCheckpoint decode_checkpoint(std::string_view bytes, const std::string& file) {
    Reader r(unwrap(bytes, kind_run, file), file);
    DropWeightCheckpoint c;
    checkpoint(r, c);
    if (!r.at_end()) r.fail("bytes left after the last field");
    return c;
}

std::string encode_finished_impact(const DropWeightRun& run) {
    Writer w;
    run_values(w, const_cast<DropWeightRun&>(run));
    return wrap(kind_finished_impact, w.take());
}

DropWeightRun decode_finished_impact(std::string_view bytes, const std::string& file) {
    Reader r(unwrap(bytes, kind_finished_impact, file), file);
    DropWeightRun run;
    run_values(r, run);
    if (!r.at_end()) r.fail("bytes left after the last field");
    try {
        run.bonds.index(run.particles);
    } catch (const std::exception& e) {
        r.fail(e.what());
    }
    return run;
}

std::string read_binary_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string(), 0, "", "cannot open the file");
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) throw InputError(path.string(), 0, "", "cannot read the file");
    return s.str();
}

void write_checkpoint_file(const std::filesystem::path& dir, const std::string& bytes) {
    const std::filesystem::path now = dir / checkpoint_file;
    const std::filesystem::path prev = dir / checkpoint_prev_file;
    std::error_code ec;
    if (std::filesystem::exists(now, ec)) {
        std::filesystem::rename(now, prev, ec);
        if (ec) throw IoError("cannot rename " + now.string() + " to " + prev.string() + ": " + ec.message());
    }
    write_file_atomic(now, bytes);
    sync_directory(dir);
}

DropWeightCheckpoint read_checkpoint(const std::filesystem::path& dir, std::string& note) {
    note.clear();
    std::string problems;
    for (const char* name : {checkpoint_file, checkpoint_prev_file}) {
        const std::filesystem::path p = dir / name;
        std::error_code ec;
        if (!std::filesystem::exists(p, ec)) {
            problems += std::string(problems.empty() ? "" : "; ") + p.string() + ": no such file";
            continue;
        }
        try {
            DropWeightCheckpoint c = decode_checkpoint(read_binary_file(p), p.string());
            if (!problems.empty())
                note = "resuming from the previous checkpoint " + p.string() + " (" + problems + ")";
            return c;
        } catch (const InputError& e) {
            problems += std::string(problems.empty() ? "" : "; ") + e.what();
        }
    }
    throw InputError(dir.string(), 0, "", "no usable checkpoint to resume from: " + problems);
}

}  // namespace ob
