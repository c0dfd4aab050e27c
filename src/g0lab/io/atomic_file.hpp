// Results are written atomically: to a temporary file in the same folder, flushed, then
// renamed over the target, so a killed run never leaves a half-written file.
#pragma once

#include <filesystem>
#include <string_view>

namespace g0lab::io {

void write_atomically(const std::filesystem::path& path, std::string_view content);

} // namespace g0lab::io
