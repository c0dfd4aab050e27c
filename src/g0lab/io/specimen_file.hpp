// The lossless specimen state file: every double stored bit-exactly (a periodic specimen's cell
// too), so a loaded specimen continues exactly as the saved one would have.
#pragma once

#include "g0lab/state/specimen.hpp"

#include <filesystem>

namespace g0lab::io {

void save_specimen(const Specimen& specimen, const std::filesystem::path& path);
Specimen load_specimen(const std::filesystem::path& path);

} // namespace g0lab::io
