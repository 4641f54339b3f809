#pragma once
/// \file journal.hpp
/// A study's journal: each finished job's CSV row (study_csv_row) appended to a file beside the
/// study's output as the job finishes, so that a study killed by any signal (SIGKILL, a node's
/// loss, a Slurm time limit) keeps its finished jobs, and the same command with --resume completes
/// it to the bytes an uninterrupted run writes.
///
/// The file: a first line naming the study,
///   # cpmsim study journal 1: <fingerprint> (cpmsim <version>, <source>)
/// then study_csv's header and one row per finished job, in the order they finished. Each row is
/// written with one write(2) as its job finishes, so a killed process loses no finished job (the
/// operating system holds the data); fsync(2) runs at most every `sync_interval` seconds, so a
/// machine that goes down loses at most that much work. A last line cut short by a kill is
/// ignored when the journal is read, and overwritten when it is appended to.

#include <cstddef>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "cpmsim/study/study.hpp"

namespace cpmsim {

/// The study's identity: a 64-bit FNV-1a hash (16 hex digits) of cpmsim's version, the base
/// scenario's text and name, the fixed overrides, the dimensions and their values, the runs and
/// the seed. Two plans with the same fingerprint run the same jobs with the same results.
std::string study_fingerprint(const StudyPlan& plan);

/// The rows a journal holds for this plan, into outcomes[job] (ran = true). Returns the number of
/// bytes up to the end of its last complete line (where appending goes on). Throws InputError
/// naming the file for a journal of another study (another fingerprint: another scenario, another
/// override, another tool version) or a file that is no journal.
std::size_t read_study_journal(const StudyPlan& plan, const std::filesystem::path& path,
                               std::vector<StudyOutcome>& outcomes);

/// Whether the file starts as a journal does (so that --resume takes either a journal or a
/// results file).
bool is_study_journal(const std::filesystem::path& path);

class StudyJournal {
 public:
  /// Creates the journal (replacing the file), or with `keep` > 0 appends to the existing one
  /// after its first `keep` bytes (read_study_journal's return, the rest being a cut line).
  /// Throws InputError when the file cannot be written.
  StudyJournal(const StudyPlan& plan, std::filesystem::path path, std::size_t keep = 0,
               double sync_interval = 2.0);
  ~StudyJournal();
  StudyJournal(const StudyJournal&) = delete;
  StudyJournal& operator=(const StudyJournal&) = delete;

  /// Appends the job's row (thread-safe). A failing write is reported once on stderr and the
  /// study goes on (the outputs at its end are what counts).
  void append(std::size_t job, const StudyOutcome& outcome);
  /// fsync now.
  void sync();
  /// Closes and deletes the file (once the study's outputs are written whole).
  void remove();
  const std::filesystem::path& path() const { return path_; }

 private:
  void write_all(const std::string& text);

  const StudyPlan& plan_;
  std::filesystem::path path_;
  double sync_interval_;
  std::mutex mutex_;
  int fd_ = -1;
  bool failed_ = false;
  double last_sync_ = 0.0;
};

/// The journal beside an output file: "<output>.partial".
std::filesystem::path study_journal_path(const std::filesystem::path& output);

}  // namespace cpmsim
