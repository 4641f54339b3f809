#include "cpmsim/study/design_journal.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/version.hpp"

namespace cpmsim {

namespace {

constexpr const char* kMagic = "# cpmsim design journal 1: ";

// A double by its exact bits: a C99 hex float ("0x1.8p-1"), or nan / inf.
std::string hex(double v) { return fmt::format("{:a}", v); }

std::vector<std::uint64_t> bits_of(const std::vector<double>& x) {
  std::vector<std::uint64_t> out(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) std::memcpy(&out[i], &x[i], sizeof(double));
  return out;
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = line.find(sep, b);
    out.push_back(line.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) return out;
    b = e + 1;
  }
}

// Two evaluations that agree bit for bit (NaN objectives included).
bool same(const DesignEvaluation& a, const DesignEvaluation& b) {
  const auto eq = [](double u, double v) { return std::memcmp(&u, &v, sizeof(double)) == 0; };
  if (a.feasible != b.feasible || !eq(a.violation, b.violation) || a.objectives.size() != b.objectives.size()) {
    return false;
  }
  for (std::size_t k = 0; k < a.objectives.size(); ++k) {
    if (!eq(a.objectives[k], b.objectives[k])) return false;
  }
  return true;
}

}  // namespace

std::string design_fingerprint(const Scenario& sc, const DesignOptions& o) {
  Fingerprint f;
  f.part(version());
  f.part(sc.source);
  f.part(scenario_to_toml(sc));
  for (const DesignVariable& v : o.vary) f.part(fmt::format("--vary {}={}:{}", v.key, hex(v.min), hex(v.max)));
  for (DesignObjective d : o.objectives) f.part(fmt::format("--objectives {}", design_objective_name(d)));
  f.part(fmt::format("--generations {}", o.generations));
  f.part(fmt::format("--population {}", o.population));
  f.part(fmt::format("--seed {}", o.seed));
  f.part(fmt::format("--resolution {}", hex(o.resolution)));
  f.part(fmt::format("--refine {}", o.refine));
  f.part(o.margin ? fmt::format("--margin {}", hex(*o.margin)) : std::string("--margin unset"));
  f.part(o.link1_density ? fmt::format("--link1-density {}", hex(*o.link1_density))
                         : std::string("--link1-density unset"));
  f.part(o.link2_density ? fmt::format("--link2-density {}", hex(*o.link2_density))
                         : std::string("--link2-density unset"));
  return f.hex();
}

DesignJournal::DesignJournal(const Scenario& sc, const DesignOptions& o, std::filesystem::path path,
                             bool resume, double sync_interval)
    : keys_(o.vary.size()), objectives_(o.objectives.size()) {
  first_line_ = fmt::format("{}{} (cpmsim {}, {})", kMagic, design_fingerprint(sc, o), version(), sc.source);
  for (const DesignVariable& v : o.vary) header_ += v.key + ",";
  header_ += "feasible,violation";
  for (DesignObjective d : o.objectives) header_ += std::string(",") + design_objective_name(d);
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  const std::size_t keep = resume && exists ? read(path) : 0;
  file_ = std::make_unique<JournalFile>(std::move(path), keep, sync_interval, "design search", "evaluations");
  if (keep == 0) {
    file_->append(first_line_ + "\n" + header_ + "\n");
  } else if (keep == first_line_.size() + 1) {
    file_->append(header_ + "\n");  // killed before the header was written whole
  }
  file_->sync();
}

std::size_t DesignJournal::read(const std::filesystem::path& path) {
  const JournalLines journal = read_journal_lines(path);
  const std::vector<std::string>& lines = journal.lines;
  const std::string what = path.string();
  if (lines.empty() && first_line_.compare(0, journal.cut.size(), journal.cut) == 0) {
    return 0;  // empty, or killed within its first line: made again
  }
  if (lines.empty() || lines[0].rfind(kMagic, 0) != 0) {
    throw InputError(fmt::format("{}: not a cpmsim design journal (its first line is not '{}...')",
                                 what, kMagic));
  }
  if (lines[0] != first_line_) {
    throw InputError(fmt::format(
        "{}: a journal of another design search: it says '{}', this search is '{}' (another "
        "scenario, --set, --vary, --objectives, --generations, --population, --seed, "
        "--resolution, --refine, --margin, density or cpmsim version); delete it, or resume the "
        "search that wrote it",
        what, lines[0].substr(std::strlen("# ")), first_line_.substr(std::strlen("# "))));
  }
  if (lines.size() < 2) return journal.complete;
  if (lines[1] != header_) {
    throw InputError(fmt::format("{}:2: the journal's header is not this search's ('{}')", what, header_));
  }
  const std::size_t fields = keys_ + 2 + objectives_;
  for (std::size_t n = 2; n < lines.size(); ++n) {
    const auto fail = [&](const std::string& why) {
      throw InputError(fmt::format("{}:{}: {}; expected {} comma-separated fields ({}) as the search "
                                   "writes them",
                                   what, n + 1, why, fields, header_));
    };
    const std::vector<std::string> cells = split(lines[n], ',');
    if (cells.size() != fields) fail(fmt::format("{} fields", cells.size()));
    const auto number = [&](std::size_t i) {
      const std::string& c = cells[i];
      char* end = nullptr;
      const double v = c.empty() ? 0.0 : std::strtod(c.c_str(), &end);
      if (c.empty() || end != c.c_str() + c.size()) fail(fmt::format("field {} '{}' is not a number", i + 1, c));
      return v;
    };
    DesignEvaluation e;
    for (std::size_t i = 0; i < keys_; ++i) {
      e.x.push_back(number(i));
      if (!std::isfinite(e.x.back())) fail(fmt::format("field {}, a design value, is not finite", i + 1));
    }
    const std::string& feasible = cells[keys_];
    if (feasible != "0" && feasible != "1") fail(fmt::format("field {} '{}' is not 0 or 1", keys_ + 1, feasible));
    e.feasible = feasible == "1";
    e.violation = number(keys_ + 1);
    for (std::size_t k = 0; k < objectives_; ++k) e.objectives.push_back(number(keys_ + 2 + k));
    const auto [at, inserted] = memo_.emplace(bits_of(e.x), e);
    if (!inserted && !same(at->second, e)) fail("the design is there twice with different values");
  }
  return journal.complete;
}

const DesignEvaluation* DesignJournal::find(const std::vector<double>& x) const {
  const auto it = memo_.find(bits_of(x));
  return it == memo_.end() ? nullptr : &it->second;
}

void DesignJournal::record(const DesignEvaluation& e) {
  std::string line;
  for (double v : e.x) line += hex(v) + ",";
  line += e.feasible ? "1," : "0,";
  line += hex(e.violation);
  for (double v : e.objectives) line += "," + hex(v);
  file_->append(line + "\n");
}

}  // namespace cpmsim
