#pragma once
// Shared helpers of the benchmark programs.
#include <fstream>
#include <sstream>
#include <string>

namespace ob::bench {

/// A field of /proc/self/status in bytes (VmHWM = peak RSS, VmRSS = current RSS); 0 if unavailable.
inline double proc_status_bytes(const std::string& field) {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind(field + ":", 0) != 0) continue;
        std::istringstream ss(line.substr(field.size() + 1));
        double kib = 0.0;
        ss >> kib;
        return kib * 1024.0;
    }
    return 0.0;
}

/// Peak resident set size of this process (VmHWM), bytes.
inline double peak_rss_bytes() { return proc_status_bytes("VmHWM"); }

}  // namespace ob::bench
