#pragma once
/// \file output.hpp
/// Output files: traces as CSV, written so that a failed run leaves no partial file.
///
/// What a path names decides how it is written:
/// - a new file or a regular file: atomically, through a temporary file in the same folder
///   renamed onto it when complete;
/// - a symbolic link (a chain of them): the same, at its final target, so that the link stays
///   and the file it points at is replaced. A dangling link creates its target (as `>` in a
///   shell does) when the target's folder exists, else it is an error naming link and target;
/// - "-", /dev/stdout, /dev/stderr, /dev/fd/N and /proc/self/fd/N: the process's file
///   descriptor (1, 2, N) itself, at its current position ("-" is standard output);
/// - a character device (/dev/null, a terminal), a FIFO or a Unix socket: opened and written
///   directly, never replaced (a FIFO waits for its reader);
/// - a directory or a block device: refused (InputError), as is a missing folder.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "cpmsim/dynamics/joint_forces.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace cpmsim {

/// Writes content to path as described above (atomically for a regular file). Throws
/// InputError naming the path (and a link's target) and the reason; leaves nothing behind.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Writes several outputs, the regular files among them all or nothing: every temporary file
/// first, then the renames; on a failure no regular file of the set is left under its
/// requested name (unless it existed before). Streams (standard output, devices, FIFOs,
/// sockets) are written last, in the order given, once every regular file is in place: a
/// failure before that writes nothing to them; a failing stream is reported (InputError) and
/// leaves the regular files of the set in place, complete.
void write_files_atomic(
    const std::vector<std::pair<std::filesystem::path, std::string>>& files);

/// Throws InputError unless path can be written as above: a file name in an existing folder, a
/// link whose target can be, a stream; not a directory. Lets a command fail before a long run
/// rather than after it.
void check_output_path(const std::filesystem::path& path);

/// True when path names the standard output: "-", /dev/stdout, /dev/fd/1 or /proc/self/fd/1
/// (spelled so; links to them are not followed).
bool is_standard_output(const std::filesystem::path& path);

/// A CSV field: s itself, or, when it holds a comma, a quote or a line break, s in quotes with
/// its quotes doubled (RFC 4180) and its line breaks made spaces (one record, one line).
std::string csv_field(const std::string& s);

/// The trace as CSV: t, q, q_dot, q_d, q_d_dot, e, e_dot, F (applied), the six passive angles,
/// the saturation flags, the requested force (before saturation) and the friction, with a header
/// line; then, only for a law with an internal state, its entries (Trace::state_names: A_hat,
/// B_hat, C_hat, E_hat, fv_x_hat, ..., FC_z_hat for the adaptive law). Full round-trip precision.
std::string trace_to_csv(const Trace& trace);

/// The same with, when joint_forces is not null (one entry per sample, trace_joint_forces of
/// sim/trace_joint_forces.hpp), the 27 columns of joint_force_columns() appended to each line.
std::string trace_to_csv(const Trace& trace, const std::vector<JointForces>* joint_forces);

/// The names of the passive joints' force columns, each preceded by a comma: ",FA1_x,FA1_y,
/// FA1_z,FA2_x,...,FA3_z,FM1_x,...,FM3_z,FB1_x,...,FB3_z" (joint A, M or B, limb 1-3, base-frame
/// component; inner body on outer: docs/joint-forces.md).
const std::string& joint_force_columns();

/// Appends the 27 values of f in the order of joint_force_columns(), each preceded by a comma,
/// at full round-trip precision.
void append_joint_forces_csv(std::string& line, const JointForces& f);

}  // namespace cpmsim
