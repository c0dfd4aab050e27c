// Results are written atomically: to a temporary file in the same folder, flushed, then
// renamed over the target, so a killed run never leaves a half-written file.
#pragma once

#include <filesystem>
#include <string_view>

namespace g0lab::io {

void write_atomically(const std::filesystem::path& path, std::string_view content);

// Makes sure results can be written into `dir` before any work is done: creates it and writes
// and removes a file there. Throws RunError naming the folder (an empty name, a file in its
// place, a folder that cannot be created or written).
void prepare_output_folder(const std::filesystem::path& dir);

} // namespace g0lab::io
