// libFuzzer target: the CSV reader and the PSD-table reader on top of it (io/csv, io/psd_csv), and the
// score of a table against itself (analysis/score). Any input either reads or fails with InputError (exit
// code 2 in the CLI); any other exception escapes and libFuzzer reports it; sanitizer findings abort.
#include "analysis/score.hpp"
#include "core/error.hpp"
#include "io/csv.hpp"
#include "io/psd_csv.hpp"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const ob::CsvTable t = ob::CsvTable::parse(text, "fuzz.csv");
        for (std::size_t r = 0; r < t.rows(); ++r)
            for (const std::string& c : t.header()) {
                (void)t.text(r, c);
                try {
                    (void)t.number(r, c);
                } catch (const ob::InputError&) {
                }
            }
        const ob::PsdTable psd = ob::parse_psd_csv(t);
        (void)ob::score_psd(psd, psd);
    } catch (const ob::InputError&) {
    }
    return 0;
}
