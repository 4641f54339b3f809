#pragma once
/// \file io.hpp
/// Output files: traces as CSV, written atomically (a temporary file in the
/// target folder, renamed when complete) so that a failed run leaves no partial file.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "cpmsim/sim/simulation.hpp"

namespace cpmsim {

/// Writes content to path through a temporary file in the same folder and a rename. Throws
/// InputError naming the path and the reason when it cannot be written; leaves nothing behind.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Writes several files all or nothing: every temporary file first, then the renames. On a
/// failure no file of the set is left under its requested name (unless it existed before).
void write_files_atomic(
    const std::vector<std::pair<std::filesystem::path, std::string>>& files);

/// Throws InputError unless path can be created as a file: its folder exists and the path is
/// not a directory. Lets a command fail before a long run rather than after it.
void check_output_path(const std::filesystem::path& path);

/// The trace as CSV: t, q, q_dot, q_d, q_d_dot, e, e_dot, F (applied), the six passive angles,
/// the saturation flags and the requested force (before saturation), with a header line. Full
/// round-trip precision.
std::string trace_to_csv(const Trace& trace);

}  // namespace cpmsim
