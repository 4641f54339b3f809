#pragma once
/// \file design_journal.hpp
/// The design search's journal: a memo of its evaluations, so that a search killed by any signal
/// loses none of them and the same command with --resume completes it to the bytes an
/// uninterrupted run writes. The search is deterministic for its seed and all its cost is in the
/// evaluations, so a resumed search runs again from the start and reads from the journal every
/// evaluation found there instead of computing it: the same candidates in the same order, the
/// same front, bit for bit.
///
/// The file ("<first output>.partial", beside the command's first output file):
///   # cpmsim design journal 1: <fingerprint> (cpmsim <version>, <source>)
///   <key>,...,feasible,violation,<objective>,...
/// then one line per evaluation, in the order they finished: the design's values, 1 or 0, the
/// violation and the objectives (NaN when infeasible), every number as a C99 hex float (its exact
/// bits; "nan", "inf" as printf writes them). Each line is one write(2); fsync(2) at most every
/// `sync_interval` seconds; a last line cut short by a kill is ignored when read and overwritten
/// when appended to (journal.hpp's JournalFile).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cpmsim/io/scenario.hpp"
#include "cpmsim/study/design.hpp"
#include "cpmsim/study/journal.hpp"

namespace cpmsim {

/// The search's identity: the Fingerprint of cpmsim's version, the scenario's file name and its
/// text as understood (scenario_to_toml, so --set overrides count), the varied keys and their
/// ranges, the objectives, the generations, the population, the seed, the resolution, the
/// refinement, the margin and the links' densities (numbers by their exact bits). The thread
/// count, the outputs and the progress bar are no part of it: they change no evaluation.
std::string design_fingerprint(const Scenario& scenario, const DesignOptions& options);

class DesignJournal {
 public:
  /// Creates the journal at `path` (replacing the file); with `resume` and a file there, reads
  /// its evaluations first and appends after them. Throws InputError naming the file for a
  /// journal of another search (another fingerprint), a file that is no design journal, a
  /// malformed line, or a file that cannot be written.
  DesignJournal(const Scenario& scenario, const DesignOptions& options, std::filesystem::path path,
                bool resume, double sync_interval = 2.0);

  /// The evaluation of the design x (its exact bits) read from the journal; null when it holds
  /// none. Thread-safe (the memo is read only once the journal is open).
  const DesignEvaluation* find(const std::vector<double>& x) const;
  /// Appends an evaluation (thread-safe); a failing write is reported once on stderr.
  void record(const DesignEvaluation& evaluation);
  /// Evaluations read from the file when it was opened.
  std::size_t resumed() const { return memo_.size(); }
  /// fsync now.
  void sync() { file_->sync(); }
  /// Closes and deletes the file (once the search's outputs are written whole).
  void remove() { file_->remove(); }
  const std::filesystem::path& path() const { return file_->path(); }

 private:
  std::size_t read(const std::filesystem::path& path);  // returns the bytes to keep

  std::size_t keys_ = 0, objectives_ = 0;
  std::string first_line_, header_;
  std::map<std::vector<std::uint64_t>, DesignEvaluation> memo_;
  std::unique_ptr<JournalFile> file_;
};

}  // namespace cpmsim
