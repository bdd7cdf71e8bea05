#include "io/csv.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace ob {

namespace {
std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return "";
    const auto e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}
std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::string field;
    std::istringstream in(line);
    while (std::getline(in, field, ',')) out.push_back(trim(field));
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
}
}  // namespace

CsvTable CsvTable::read(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file, 0, "", "cannot open the CSV file");
    std::stringstream s;
    s << in.rdbuf();
    return parse(s.str(), file);
}

CsvTable CsvTable::parse(const std::string& text, const std::string& file) {
    CsvTable t;
    t.m_file = file;
    if (const auto nul = text.find('\0'); nul != std::string::npos) {
        const int line = 1 + static_cast<int>(std::count(
                                 text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n'));
        throw InputError(file, line, "", "not a text file (contains NUL bytes)");
    }
    std::istringstream in(text);
    std::string raw;
    int line_no = 0;
    while (std::getline(in, raw)) {
        ++line_no;
        const std::string line = trim(raw);
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> fields = split(line);
        if (t.m_header.empty()) {
            for (std::size_t k = 0; k < fields.size(); ++k) {
                if (fields[k].empty())
                    throw InputError(file, line_no, "",
                                     "column " + std::to_string(k + 1) + " of the header has no name");
                for (std::size_t j = 0; j < k; ++j)
                    if (fields[j] == fields[k])
                        throw InputError(file, line_no, fields[k], "duplicate column");
            }
            t.m_header = fields;
            t.m_header_line = line_no;
            continue;
        }
        if (fields.size() != t.m_header.size())
            throw InputError(file, line_no, "",
                             "expected " + std::to_string(t.m_header.size()) +
                                 " fields as in the header, got " + std::to_string(fields.size()));
        t.m_rows.push_back(std::move(fields));
        t.m_lines.push_back(line_no);
    }
    if (t.m_header.empty()) throw InputError(file, 0, "", "empty CSV file: no header line");
    return t;
}

bool CsvTable::has_column(const std::string& name) const {
    for (const auto& h : m_header)
        if (h == name) return true;
    return false;
}

std::size_t CsvTable::column(const std::string& name) const {
    for (std::size_t k = 0; k < m_header.size(); ++k)
        if (m_header[k] == name) return k;
    std::string cols;
    for (const auto& h : m_header) cols += (cols.empty() ? "" : ", ") + h;
    throw InputError(m_file, m_header_line, name, "no such column; columns are: " + cols);
}

void CsvTable::require(const std::vector<std::string>& columns) const {
    for (const auto& c : columns) column(c);
}

const std::string& CsvTable::text(std::size_t row, const std::string& name) const {
    return m_rows[row][column(name)];
}

double CsvTable::number(std::size_t row, const std::string& name) const {
    const std::string& s = text(row, name);
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v))
        throw InputError(m_file, m_lines[row], name, "expected a finite number, got \"" + s + "\"");
    return v;
}

}  // namespace ob
