#pragma once
// A job's result as bytes: the executor moves strings between ranks, and each kind of job (drop-weight
// replicates, rock tests) writes its result with a ByteWriter and reads it back with a ByteReader. Values
// go in host byte order (all ranks of one run are the same build on the same kind of machine).
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace ob {

class ByteWriter {
public:
    void put(double v) { m_s.append(reinterpret_cast<const char*>(&v), sizeof v); }
    void put(std::uint64_t v) { m_s.append(reinterpret_cast<const char*>(&v), sizeof v); }
    void put(const std::string& v) {
        put(static_cast<std::uint64_t>(v.size()));
        m_s.append(v);
    }
    std::string take() { return std::move(m_s); }

private:
    std::string m_s;
};

/// Reads what a ByteWriter wrote, in the same order; a short string is an error naming `what`.
class ByteReader {
public:
    ByteReader(const std::string& s, const char* what) : m_s(s), m_what(what) {}
    template <class T>
    T get() {
        need(sizeof(T));
        T v;
        std::memcpy(&v, m_s.data() + m_pos, sizeof v);
        m_pos += sizeof v;
        return v;
    }
    std::string text() {
        const auto n = get<std::uint64_t>();
        need(n);
        std::string v = m_s.substr(m_pos, n);
        m_pos += n;
        return v;
    }

private:
    void need(std::size_t n) const {
        if (m_pos + n > m_s.size()) throw std::runtime_error(std::string("calibration: truncated ") + m_what);
    }
    const std::string& m_s;
    const char* m_what;
    std::size_t m_pos = 0;
};

}  // namespace ob
