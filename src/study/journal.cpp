#include "cpmsim/study/journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/version.hpp"

namespace cpmsim {

namespace {

constexpr const char* kMagic = "# cpmsim study journal 1: ";

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::uint64_t fnv1a(const std::string& s, std::uint64_t h) {
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::string read_all(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read the journal", path.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string first_line(const StudyPlan& plan) {
  return fmt::format("{}{} (cpmsim {}, {})", kMagic, study_fingerprint(plan), version(), plan.source);
}

}  // namespace

void Fingerprint::part(const std::string& text) {
  hash_ = fnv1a(std::to_string(text.size()) + ":", hash_);
  hash_ = fnv1a(text, hash_);
}

std::string Fingerprint::hex() const { return fmt::format("{:016x}", hash_); }

JournalLines read_journal_lines(const std::filesystem::path& path) {
  const std::string text = read_all(path);
  JournalLines out;
  // The complete lines only: a kill can cut the last one.
  out.complete = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  for (std::size_t b = 0; b < out.complete;) {
    const std::size_t e = text.find('\n', b);
    out.lines.push_back(text.substr(b, e - b));
    b = e + 1;
  }
  out.cut = text.substr(out.complete);
  return out;
}

std::filesystem::path study_journal_path(const std::filesystem::path& output) {
  return std::filesystem::path(output.string() + ".partial");
}

JournalFile::JournalFile(std::filesystem::path path, std::size_t keep, double sync_interval,
                         std::string owner, std::string items)
    : path_(std::move(path)),
      sync_interval_(sync_interval),
      owner_(std::move(owner)),
      items_(std::move(items)),
      last_sync_(now_seconds()) {
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (keep > 0 ? 0 : O_TRUNC);
  fd_ = ::open(path_.c_str(), flags, 0644);
  if (fd_ < 0) {
    throw InputError(fmt::format("{}: cannot write the {}'s journal ({})", path_.string(), owner_,
                                 std::strerror(errno)));
  }
  if (keep > 0) {
    // Drop a line a kill cut short, then append after the complete ones.
    if (::ftruncate(fd_, static_cast<off_t>(keep)) != 0 ||
        ::lseek(fd_, static_cast<off_t>(keep), SEEK_SET) < 0) {
      const std::string why = std::strerror(errno);
      ::close(fd_);
      fd_ = -1;
      throw InputError(fmt::format("{}: cannot append to the journal ({})", path_.string(), why));
    }
  }
}

JournalFile::~JournalFile() {
  if (fd_ >= 0) {
    ::fsync(fd_);
    ::close(fd_);
  }
}

void JournalFile::write_all(const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (!failed_) {
        std::fprintf(stderr, "cpmsim: warning: %s: writing the journal failed (%s); the %s "
                             "goes on, but a kill now would lose its %s\n",
                     path_.c_str(), std::strerror(errno), owner_.c_str(), items_.c_str());
      }
      failed_ = true;
      return;
    }
    done += static_cast<std::size_t>(n);
  }
}

void JournalFile::append(const std::string& text) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (fd_ < 0) return;
  write_all(text);  // one write: the text is the operating system's once it returns
  const double t = now_seconds();
  if (t - last_sync_ >= sync_interval_) {
    ::fsync(fd_);
    last_sync_ = t;
  }
}

void JournalFile::sync() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (fd_ >= 0) ::fsync(fd_);
  last_sync_ = now_seconds();
}

void JournalFile::remove() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

std::string study_fingerprint(const StudyPlan& plan) {
  Fingerprint f;
  f.part(version());
  f.part(plan.source);
  f.part(plan.text);
  for (const Override& o : plan.overrides) f.part(o.origin);
  for (const StudyDimension& d : plan.dimensions) {
    f.part(d.flag + " " + d.key);
    for (const std::string& v : d.values) f.part(v);
  }
  f.part(std::to_string(plan.runs));
  f.part(std::to_string(plan.seed));
  return f.hex();
}

bool is_study_journal(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(std::strlen(kMagic), '\0');
  return in && in.read(head.data(), static_cast<std::streamsize>(head.size())) && head == kMagic;
}

std::size_t read_study_journal(const StudyPlan& plan, const std::filesystem::path& path,
                               std::vector<StudyOutcome>& outcomes) {
  const JournalLines journal = read_journal_lines(path);
  const std::vector<std::string>& lines = journal.lines;
  const std::string what = path.string();
  if (lines.empty() || lines[0].rfind(kMagic, 0) != 0) {
    throw InputError(fmt::format("{}: not a cpmsim study journal (its first line is not '{}...')",
                                 what, kMagic));
  }
  const std::string expected = first_line(plan);
  if (lines[0] != expected) {
    throw InputError(fmt::format(
        "{}: a journal of another study: it says '{}', this study is '{}' (another scenario, "
        "override, dimension, seed or cpmsim version); delete it, or resume the study that wrote "
        "it",
        what, lines[0].substr(std::strlen("# ")), expected.substr(std::strlen("# "))));
  }
  if (lines.size() < 2) return journal.complete;  // killed before the header was written whole
  if (lines[1] != study_csv_header(plan)) {
    throw InputError(fmt::format("{}:2: the journal's header is not this study's ('{}')", what,
                                 study_csv_header(plan)));
  }
  read_study_csv_rows(plan, lines, 2, what, outcomes);
  return journal.complete;
}

StudyJournal::StudyJournal(const StudyPlan& plan, std::filesystem::path path, std::size_t keep,
                           double sync_interval)
    : plan_(plan), file_(std::move(path), keep, sync_interval, "study", "jobs") {
  if (keep > 0) {
    // A journal cut within its first two lines has no header yet.
    const std::string text = read_all(file_.path());
    std::size_t newlines = 0;
    for (const char c : text) newlines += c == '\n' ? 1 : 0;
    if (newlines == 1) file_.append(study_csv_header(plan_) + "\n");
  } else {
    file_.append(first_line(plan_) + "\n" + study_csv_header(plan_) + "\n");
  }
  file_.sync();
}

void StudyJournal::append(std::size_t job, const StudyOutcome& outcome) {
  file_.append(study_csv_row(plan_, job, outcome) + "\n");
}

}  // namespace cpmsim
