#pragma once
// A small CSV reader for the data files orebreak consumes (shared/data format): '#' lines are comments,
// the first other line is the header, fields are comma-separated numbers or text. Errors are InputError
// with the file, line and column name.
#include <string>
#include <vector>

namespace ob {

class CsvTable {
public:
    /// Reads and parses `file`; throws InputError if it cannot be read or is malformed.
    static CsvTable read(const std::string& file);
    static CsvTable parse(const std::string& text, const std::string& file);

    std::size_t rows() const { return m_rows.size(); }
    const std::vector<std::string>& header() const { return m_header; }
    bool has_column(const std::string& name) const;
    /// The numeric value in row r of column `name` (InputError naming file:line:column if not a number).
    double number(std::size_t row, const std::string& name) const;
    const std::string& text(std::size_t row, const std::string& name) const;
    int line(std::size_t row) const { return m_lines[row]; }
    /// Source line of the header (0 if there is none).
    int header_line() const { return m_header_line; }
    const std::string& file() const { return m_file; }
    /// Throws unless every listed column exists (the message lists the columns found).
    void require(const std::vector<std::string>& columns) const;

private:
    std::size_t column(const std::string& name) const;
    std::string m_file;
    std::vector<std::string> m_header;
    std::vector<std::vector<std::string>> m_rows;
    std::vector<int> m_lines;
    int m_header_line = 0;
};

}  // namespace ob
