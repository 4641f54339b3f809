#pragma once
// What made an output: every JSON file and report of the command line records the tool's
// version ("tool_version") and the command that chose its content ("command").
//
// The command is the command line without the options that choose only where the outputs go
// or how the work is run (--json, --csv, --report, --report-assets, -o/--output,
// --scenario-out, --sizing-csv, --moves-csv, --csv-dir; --threads, --shard, --resume): so a
// study's output stays the same bytes whatever the thread count, shard split, MPI rank count
// or resumption that made it, and the recorded command, run again, makes the same content.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cpmsim::cli {

/// The recorded command of the arguments (argv[1..]): "cpmsim" and the arguments without the
/// options above and their values (as "--json F" or "--json=F"), each quoted for a POSIX shell
/// where it needs to be.
std::string recorded_command(const std::vector<std::string>& arguments);

/// Sets the command the outputs of this process record (main, once).
void set_recorded_command(std::string command);
const std::string& recorded_command();

/// `j` (a JSON object) with "tool_version" and "command" added.
nlohmann::json stamped(nlohmann::json j);

}  // namespace cpmsim::cli
