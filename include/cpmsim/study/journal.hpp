#pragma once
/// \file journal.hpp
/// Journals: what a long command has finished, appended to a file beside its output as it
/// finishes, so that a kill by any signal loses none of it. First what every journal shares (its
/// fingerprint, its lines, its file), then the study's (sweep, montecarlo), then the journal of
/// runs (tune, postures, compare); the design search's is design_journal.hpp.
///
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

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/compare.hpp"
#include "cpmsim/study/study.hpp"

namespace cpmsim {

// ---- What every journal shares (the study's below, the design search's in design_journal.hpp) --

/// A journal's identity: a 64-bit FNV-1a hash of a list of parts, each hashed with its length so
/// that no two different lists hash the same text.
class Fingerprint {
 public:
  void part(const std::string& text);
  /// The hash as 16 hex digits.
  std::string hex() const;

 private:
  std::uint64_t hash_ = 14695981039346656037ULL;
};

/// The complete lines of a journal (without their '\n'), `complete`, the bytes up to the end of
/// the last complete line (where appending goes on), and `cut`, what follows it: a last line cut
/// short by a kill (empty when none).
struct JournalLines {
  std::vector<std::string> lines;
  std::size_t complete = 0;
  std::string cut;
};
/// Reads them; throws InputError naming the file when it cannot be read.
JournalLines read_journal_lines(const std::filesystem::path& path);

/// A journal's file, appended to as work finishes: each append is one write(2), so a killed
/// process loses nothing appended (the operating system holds the data); fsync(2) runs at most
/// every `sync_interval` seconds.
class JournalFile {
 public:
  /// Creates the file (replacing it), or with `keep` > 0 opens it, cuts it to its first `keep`
  /// bytes (read_journal_lines' `complete`) and appends after them. `owner` says whose journal it
  /// is in messages ("study", "design search"), `items` what a kill would lose ("jobs").
  /// Throws InputError when the file cannot be written.
  JournalFile(std::filesystem::path path, std::size_t keep, double sync_interval, std::string owner,
              std::string items);
  ~JournalFile();
  JournalFile(const JournalFile&) = delete;
  JournalFile& operator=(const JournalFile&) = delete;

  /// Appends the text with one write (thread-safe). A failing write is reported once on stderr
  /// and the work goes on (its outputs at the end are what counts).
  void append(const std::string& text);
  /// fsync now.
  void sync();
  /// Closes and deletes the file (once the outputs are written whole).
  void remove();
  const std::filesystem::path& path() const { return path_; }

 private:
  void write_all(const std::string& text);  // the caller holds mutex_

  std::filesystem::path path_;
  double sync_interval_;
  std::string owner_, items_;
  std::mutex mutex_;
  int fd_ = -1;
  bool failed_ = false;
  double last_sync_ = 0.0;
};

/// The journal beside an output file: "<output>.partial".
std::filesystem::path study_journal_path(const std::filesystem::path& output);

// ---- The study's journal ---------------------------------------------------------------------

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
  StudyJournal(const StudyJournal&) = delete;
  StudyJournal& operator=(const StudyJournal&) = delete;

  /// Appends the job's row (thread-safe). A failing write is reported once on stderr and the
  /// study goes on (the outputs at its end are what counts).
  void append(std::size_t job, const StudyOutcome& outcome);
  /// fsync now.
  void sync() { file_.sync(); }
  /// Closes and deletes the file (once the study's outputs are written whole).
  void remove() { file_.remove(); }
  const std::filesystem::path& path() const { return file_.path(); }

 private:
  const StudyPlan& plan_;
  JournalFile file_;
};

// ---- The journal of runs (tune, postures, compare) ---------------------------------------------

/// A memo of finished runs, each under a key that the command chooses (a compare job's index, a
/// tune or postures run's job_memo_key): a command killed by any signal loses none of them, and
/// the same command with --resume runs again from the start, reading every run the journal holds
/// instead of running it (the design memo's way: design_journal.hpp), so that its outputs are
/// the bytes an uninterrupted run writes.
///
/// The file:
///   # cpmsim <command> journal 1: <fingerprint> (cpmsim <version>, <source>)
///   key<TAB>run
/// then one line per finished run, in the order they finished: its key, a tab and the run as one
/// line of JSON whose numbers are C99 hex floats in strings (their exact bits, NaN and infinities
/// included; journal_number). Each line is one write(2); fsync(2) at most every `sync_interval`
/// seconds; a last line cut short by a kill is ignored when read and overwritten when appended
/// to (JournalFile).
class RunJournal {
 public:
  /// Creates the journal at `path` (replacing the file); with `resume` and a file there, reads
  /// its runs first and appends after them. `command` names the journal ("tune"), `fingerprint`
  /// is the command's identity (a Fingerprint's hex: the tool's version, the scenario as read and
  /// every option that changes a run), `source` the scenario's file name. Throws InputError
  /// naming the file for a journal of another command or run (another fingerprint), a file that
  /// is no such journal, a malformed line, or a file that cannot be written.
  RunJournal(const std::string& command, const std::string& fingerprint, const std::string& source,
             std::filesystem::path path, bool resume, double sync_interval = 2.0);

  /// The run recorded under `key` (read from the file when it was opened), or null.
  /// Thread-safe (the memo is read only once the journal is open).
  const nlohmann::json* find(const std::string& key) const;
  /// Appends a run (thread-safe); a failing write is reported once on stderr.
  void record(const std::string& key, const nlohmann::json& run);
  /// Runs read from the file when it was opened.
  std::size_t resumed() const { return memo_.size(); }
  /// Runs recorded since.
  std::size_t recorded() const { return recorded_.load(); }
  /// "<file>:<line>" of the run recorded under `key` (for a message about it).
  std::string where(const std::string& key) const;
  /// fsync now.
  void sync() { file_->sync(); }
  /// Closes and deletes the file (once the command's outputs are written whole).
  void remove() { file_->remove(); }
  const std::filesystem::path& path() const { return file_->path(); }

 private:
  std::size_t read(const std::filesystem::path& path);  // returns the bytes to keep

  std::string first_line_;
  std::map<std::string, std::pair<nlohmann::json, std::size_t>> memo_;  // the run and its line
  std::atomic<std::size_t> recorded_{0};
  std::unique_ptr<JournalFile> file_;
};

/// A number as a journal of runs holds it: a C99 hex float ("0x1.8p-1"; "nan", "inf", "-inf").
std::string journal_number(double value);

/// A run of a batch (everything but its trace) as a journal line holds it, and back. The reader
/// throws InputError naming `where` (RunJournal::where) for a record it cannot read.
nlohmann::json batch_outcome_to_journal(const BatchOutcome& outcome);
BatchOutcome batch_outcome_from_journal(const nlohmann::json& run, const std::string& where);

/// A compared run (a study's outcome, its RMS force and chattering), and back.
nlohmann::json compare_run_to_journal(const CompareRun& run);
CompareRun compare_run_from_journal(const nlohmann::json& run, const std::string& where);

/// What tune and postures vary between the runs of one command (the scenario and the options
/// being the journal's fingerprint): the law, its gains (kp, kd, lambda by their exact bits),
/// the posture and the early stops of the searches' probes.
std::string job_memo_key(const BatchJob& job);

/// The BatchMemo of a RunJournal (BatchOptions::memo): runs under job_memo_key.
class RunJournalMemo : public BatchMemo {
 public:
  explicit RunJournalMemo(RunJournal& journal) : journal_(journal) {}
  bool find(const BatchJob& job, BatchOutcome& outcome) const override;
  void record(const BatchJob& job, const BatchOutcome& outcome) override;
  /// Runs taken from the journal so far.
  std::size_t found() const { return found_.load(); }

 private:
  RunJournal& journal_;
  mutable std::atomic<std::size_t> found_{0};
};

}  // namespace cpmsim
