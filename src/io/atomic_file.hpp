#pragma once
// Output files are written atomically: to a temporary file in the same directory, flushed to disk,
// then renamed over the target, so a reader never sees a half-written file. Failures are IoError.
#include <filesystem>
#include <string>

namespace ob {

void write_file_atomic(const std::filesystem::path& path, const std::string& content);
/// Creates the directory (and parents) if needed.
void ensure_directory(const std::filesystem::path& dir);

}  // namespace ob
