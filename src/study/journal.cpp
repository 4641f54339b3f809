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

#include "cpmsim/control/controller.hpp"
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

// ---- The journal of runs ---------------------------------------------------------------------

namespace {

constexpr const char* kRunMagic = "# cpmsim ";
constexpr const char* kRunMagicEnd = " journal 1: ";
constexpr const char* kRunHeader = "key\trun";

// Every field of these is written: a new one must be added to the journal's records too.
static_assert(sizeof(ActuatorSizing) == 10 * sizeof(double),
              "ActuatorSizing changed: update sizing_to_journal and sizing_from_journal");
static_assert(sizeof(Metrics) == 9 * sizeof(double) + 3 * sizeof(std::size_t) + 3 * sizeof(ActuatorSizing),
              "Metrics changed: update metrics_to_journal and metrics_from_journal");

// A record's fields, read with the record's place in messages.
class RunRecordReader {
 public:
  RunRecordReader(const nlohmann::json& run, const std::string& where) : run_(run), where_(where) {
    if (!run_.is_object()) fail("the run is not a JSON object");
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(fmt::format("{}: {}; expected a run as cpmsim writes it (delete the journal "
                                 "to run the command whole)",
                                 where_, why));
  }
  const nlohmann::json& field(const char* name) const {
    const auto it = run_.find(name);
    if (it == run_.end()) fail(fmt::format("no field '{}'", name));
    return *it;
  }
  double number(const nlohmann::json& v, const char* name) const {
    if (!v.is_string()) fail(fmt::format("'{}' is not a number in a string", name));
    const std::string& t = v.get_ref<const std::string&>();
    char* end = nullptr;
    const double x = t.empty() ? 0.0 : std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size()) fail(fmt::format("'{}' = '{}' is not a number", name, t));
    return x;
  }
  double number(const char* name) const { return number(field(name), name); }
  std::vector<double> numbers(const char* name, std::size_t n) const {
    const nlohmann::json& v = field(name);
    if (!v.is_array() || v.size() != n) fail(fmt::format("'{}' is not an array of {} numbers", name, n));
    std::vector<double> out;
    for (const nlohmann::json& x : v) out.push_back(number(x, name));
    return out;
  }
  std::int64_t whole(const char* name) const {
    const nlohmann::json& v = field(name);
    if (!v.is_number_integer()) fail(fmt::format("'{}' is not a whole number", name));
    return v.get<std::int64_t>();
  }
  std::string text(const char* name) const {
    const nlohmann::json& v = field(name);
    if (!v.is_string()) fail(fmt::format("'{}' is not a string", name));
    return v.get<std::string>();
  }

 private:
  const nlohmann::json& run_;
  const std::string& where_;
};

nlohmann::json metrics_to_journal(const Metrics& m) {
  nlohmann::json a = nlohmann::json::array();
  for (const ActuatorSizing& s : m.actuators) {
    for (const double v : {s.peak_force, s.rms_force, s.peak_requested_force, s.rms_requested_force,
                           s.peak_speed, s.peak_power, s.positive_work, s.net_work,
                           s.positive_work_per_period, s.net_work_per_period}) {
      a.push_back(journal_number(v));
    }
  }
  nlohmann::json v = nlohmann::json::array();
  for (const double x : {m.position_rsme, m.velocity_rsme, m.max_position_error_after_settle,
                         m.peak_force, m.saturated_fraction, m.saturated_fraction_after_settle,
                         m.force_step_after_settle, m.chattering, m.period}) {
    v.push_back(journal_number(x));
  }
  return {{"metric_values", v},
          {"actuators", a},
          {"samples", m.samples},
          {"samples_after_settle", m.samples_after_settle},
          {"periods", m.periods}};
}

Metrics metrics_from_journal(const RunRecordReader& r) {
  Metrics out;
  const std::vector<double> v = r.numbers("metric_values", 9);
  std::size_t i = 0;
  for (double* x : {&out.position_rsme, &out.velocity_rsme, &out.max_position_error_after_settle,
                    &out.peak_force, &out.saturated_fraction, &out.saturated_fraction_after_settle,
                    &out.force_step_after_settle, &out.chattering, &out.period}) {
    *x = v[i++];
  }
  const std::vector<double> a = r.numbers("actuators", 30);
  i = 0;
  for (ActuatorSizing& s : out.actuators) {
    for (double* x : {&s.peak_force, &s.rms_force, &s.peak_requested_force, &s.rms_requested_force,
                      &s.peak_speed, &s.peak_power, &s.positive_work, &s.net_work,
                      &s.positive_work_per_period, &s.net_work_per_period}) {
      *x = a[i++];
    }
  }
  const auto count = [&](const char* name) {
    const std::int64_t n = r.whole(name);
    if (n < 0) r.fail(fmt::format("'{}' = {} is negative", name, n));
    return static_cast<std::size_t>(n);
  };
  out.samples = count("samples");
  out.samples_after_settle = count("samples_after_settle");
  out.periods = count("periods");
  return out;
}

}  // namespace

std::string journal_number(double value) { return fmt::format("{:a}", value); }

RunJournal::RunJournal(const std::string& command, const std::string& fingerprint,
                       const std::string& source, std::filesystem::path path, bool resume,
                       double sync_interval) {
  first_line_ = fmt::format("{}{}{}{} (cpmsim {}, {})", kRunMagic, command, kRunMagicEnd, fingerprint,
                            version(), source);
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  const std::size_t keep = resume && exists ? read(path) : 0;
  file_ = std::make_unique<JournalFile>(std::move(path), keep, sync_interval, command, "runs");
  if (keep == 0) {
    file_->append(first_line_ + "\n" + kRunHeader + "\n");
  } else if (keep == first_line_.size() + 1) {
    file_->append(std::string(kRunHeader) + "\n");  // killed before the header was written whole
  }
  file_->sync();
}

std::size_t RunJournal::read(const std::filesystem::path& path) {
  const JournalLines journal = read_journal_lines(path);
  const std::vector<std::string>& lines = journal.lines;
  const std::string what = path.string();
  if (lines.empty() && first_line_.compare(0, journal.cut.size(), journal.cut) == 0) {
    return 0;  // empty, or killed within its first line: made again
  }
  const std::string magic = first_line_.substr(0, first_line_.find(kRunMagicEnd) + std::strlen(kRunMagicEnd));
  if (lines.empty() || lines[0].rfind(magic, 0) != 0) {
    throw InputError(fmt::format("{}: not a cpmsim journal of this command (its first line is not "
                                 "'{}...')",
                                 what, magic));
  }
  if (lines[0] != first_line_) {
    throw InputError(fmt::format(
        "{}: a journal of another run: it says '{}', this run is '{}' (another scenario, --set, "
        "option or cpmsim version); delete it, or resume the run that wrote it",
        what, lines[0].substr(std::strlen("# ")), first_line_.substr(std::strlen("# "))));
  }
  if (lines.size() < 2) return journal.complete;
  if (lines[1] != kRunHeader) {
    throw InputError(fmt::format("{}:2: the journal's header is not '{}'", what, "key<TAB>run"));
  }
  for (std::size_t n = 2; n < lines.size(); ++n) {
    const std::string& line = lines[n];
    const std::size_t tab = line.find('\t');
    const auto fail = [&](const std::string& why) {
      throw InputError(fmt::format("{}:{}: {}; expected a key, a tab and a run as one line of JSON "
                                   "(as cpmsim writes them)",
                                   what, n + 1, why));
    };
    if (tab == std::string::npos || tab == 0) fail("no key before a tab");
    nlohmann::json run;
    try {
      run = nlohmann::json::parse(line.substr(tab + 1));
    } catch (const nlohmann::json::exception& e) {
      fail(fmt::format("the run is not JSON ({})", e.what()));
    }
    if (!run.is_object()) fail("the run is not a JSON object");
    const std::string key = line.substr(0, tab);
    const auto [at, inserted] = memo_.emplace(key, std::make_pair(run, n + 1));
    if (!inserted && at->second.first != run) fail(fmt::format("the run '{}' is there twice with different values", key));
  }
  return journal.complete;
}

const nlohmann::json* RunJournal::find(const std::string& key) const {
  const auto it = memo_.find(key);
  return it == memo_.end() ? nullptr : &it->second.first;
}

std::string RunJournal::where(const std::string& key) const {
  const auto it = memo_.find(key);
  return it == memo_.end() ? path().string()
                           : fmt::format("{}:{}", path().string(), it->second.second);
}

void RunJournal::record(const std::string& key, const nlohmann::json& run) {
  file_->append(key + "\t" + run.dump() + "\n");
  recorded_.fetch_add(1);
}

nlohmann::json batch_outcome_to_journal(const BatchOutcome& o) {
  nlohmann::json j = metrics_to_journal(o.metrics);
  const SimulationStatus& s = o.status;
  j["status"] = static_cast<int>(s.code);
  j["time"] = journal_number(s.time);
  j["limb"] = s.limb;
  j["position"] = {journal_number(s.position.x()), journal_number(s.position.y()),
                   journal_number(s.position.z())};
  j["singularity_measure"] = journal_number(s.singularity_measure);
  j["detail"] = std::string(s.detail.data());
  j["controller_evaluations"] = o.controller_evaluations;
  j["saturated_evaluations"] = o.saturated_evaluations;
  j["peak_requested_force"] = journal_number(o.peak_requested_force);
  return j;
}

BatchOutcome batch_outcome_from_journal(const nlohmann::json& run, const std::string& where) {
  const RunRecordReader r(run, where);
  BatchOutcome o;
  o.ran = true;
  o.metrics = metrics_from_journal(r);
  const std::int64_t code = r.whole("status");
  if (code < 0 || code > static_cast<std::int64_t>(SimulationStatusCode::stopped_early)) {
    r.fail(fmt::format("'status' = {} is no status code", code));
  }
  SimulationStatus& s = o.status;
  s.code = static_cast<SimulationStatusCode>(code);
  s.time = r.number("time");
  s.limb = static_cast<int>(r.whole("limb"));
  const std::vector<double> p = r.numbers("position", 3);
  s.position = Eigen::Vector3d(p[0], p[1], p[2]);
  s.singularity_measure = r.number("singularity_measure");
  const std::string detail = r.text("detail");
  if (detail.size() >= s.detail.size()) r.fail("'detail' is longer than a status holds");
  std::copy(detail.begin(), detail.end(), s.detail.begin());
  o.controller_evaluations = r.whole("controller_evaluations");
  o.saturated_evaluations = r.whole("saturated_evaluations");
  o.peak_requested_force = r.number("peak_requested_force");
  return o;
}

nlohmann::json compare_run_to_journal(const CompareRun& run) {
  const StudyOutcome& o = run.outcome;
  nlohmann::json j = metrics_to_journal(o.metrics);
  j["status"] = o.status;
  j["message"] = o.message;
  j["health"] = o.health;
  j["peak_requested_force"] = journal_number(o.peak_requested_force);
  j["rms_force"] = journal_number(run.rms_force);
  j["chattering"] = journal_number(run.chattering);
  return j;
}

CompareRun compare_run_from_journal(const nlohmann::json& run, const std::string& where) {
  const RunRecordReader r(run, where);
  CompareRun c;
  StudyOutcome& o = c.outcome;
  o.ran = true;
  o.metrics = metrics_from_journal(r);
  o.status = r.text("status");
  o.message = r.text("message");
  o.health = r.text("health");
  o.peak_requested_force = r.number("peak_requested_force");
  c.rms_force = r.number("rms_force");
  c.chattering = r.number("chattering");
  return c;
}

std::string job_memo_key(const BatchJob& job) {
  const ControllerParams& c = job.controller;
  const auto vec = [](const Eigen::Vector3d& v) {
    return fmt::format("{},{},{}", journal_number(v.x()), journal_number(v.y()), journal_number(v.z()));
  };
  const std::optional<double>& stop = job.options.stop_if_error_after_settle_exceeds;
  return fmt::format("{} kp={} kd={} lambda={} posture={:+d},{:+d},{:+d} stop_error={} "
                     "stop_on_saturation={}",
                     controller_name(c.type), vec(c.kp), vec(c.kd), vec(c.lambda),
                     job.robot.posture[0], job.robot.posture[1], job.robot.posture[2],
                     stop ? journal_number(*stop) : std::string("none"),
                     job.options.stop_on_saturation ? 1 : 0);
}

bool RunJournalMemo::find(const BatchJob& job, BatchOutcome& outcome) const {
  const std::string key = job_memo_key(job);
  const nlohmann::json* run = journal_.find(key);
  if (run == nullptr) return false;
  outcome = batch_outcome_from_journal(*run, journal_.where(key));
  found_.fetch_add(1);
  return true;
}

void RunJournalMemo::record(const BatchJob& job, const BatchOutcome& outcome) {
  journal_.record(job_memo_key(job), batch_outcome_to_journal(outcome));
}

}  // namespace cpmsim
