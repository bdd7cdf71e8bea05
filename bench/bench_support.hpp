#pragma once
// Shared helpers of the benchmark programs.
#include <fstream>
#include <string>

namespace ob::bench {

/// Peak resident set size of this process (VmHWM), bytes.
inline double peak_rss_bytes() {
    std::ifstream in("/proc/self/status");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) * 1024.0;
    return 0.0;
}

}  // namespace ob::bench
