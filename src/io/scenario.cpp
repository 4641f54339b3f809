#include "cpmsim/io/scenario.hpp"
#include "cpmsim/io/scenario_keys.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "cpmsim/control/anfis_model.hpp"
#include "cpmsim/control/adaptive.hpp"
#include "cpmsim/control/sliding_mode.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/paper.hpp"
#include "uncertainty_reader.hpp"
#include "overrides_toml.hpp"

namespace cpmsim {

namespace {

// Reads typed values out of a parsed TOML document, with messages that name the location.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  std::string where(const toml::source_region& r) const {
    if (r.path != nullptr && *r.path != source_) return *r.path;  // an override's origin
    if (r.begin.line == 0) return source_;
    return fmt::format("{}:{}:{}", source_, r.begin.line, r.begin.column);
  }

  [[noreturn]] void fail(const toml::node& n, const std::string& key,
                         const std::string& what) const {
    throw InputError(fmt::format("{}: {} = {}: {}", where(n.source()), key, show(n), what), key);
  }

  static std::string show(const toml::node& n) {
    std::string s;
    append_value(n, s);
    if (s.size() > 80) s = s.substr(0, 77) + "...";
    return s;
  }

  // Arrays are spelled out here, not by toml++'s printer: toml++ 3.3.0 casts the negative
  // logarithm of a float below 1 to size_t while laying an array out (undefined behaviour,
  // found by fuzz/scenario_fuzzer.cpp). Stops once past the 80 characters show() keeps.
  static void append_value(const toml::node& n, std::string& s) {
    if (n.is_table()) {
      s += "(a table)";
    } else if (const auto* a = n.as_array()) {
      s += '[';
      for (std::size_t i = 0; i < a->size() && s.size() <= 80; ++i) {
        if (i > 0) s += ", ";
        append_value(*a->get(i), s);
      }
      s += ']';
    } else if (const auto* f = n.as_floating_point()) {
      // Shortest form that reads back (-0.175, not -0.17499...), kept recognisably a float.
      std::string v = fmt::format("{}", f->get());
      if (v.find_first_of(".eEn") == std::string::npos) v += ".0";
      s += v;
    } else {
      std::ostringstream os;
      n.visit([&os](const auto& v) { os << v; });
      s += os.str();
    }
  }

  // The table `name` of root, or nullptr when absent; anything but a table is an error.
  const toml::table* section(const toml::table& root, const char* name) const {
    const toml::node* n = root.get(name);
    if (n == nullptr) return nullptr;
    if (!n->is_table()) fail(*n, name, "expected a table [" + std::string(name) + "]");
    return n->as_table();
  }

  void only_keys(const toml::table& t, const std::string& prefix,
                 const std::vector<std::string_view>& allowed) const {
    for (auto&& [k, v] : t) {
      bool ok = false;
      for (std::string_view a : allowed) ok = ok || k.str() == a;
      if (!ok) {
        std::string list;
        for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        throw InputError(fmt::format("{}: unknown key '{}'; expected one of: {}",
                                     where(k.source()), key, list),
                         key);
      }
    }
  }

  double number(const toml::node& n, const std::string& key) const {
    if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
    if (const auto* f = n.as_floating_point()) return f->get();
    fail(n, key, "expected a number");
  }

  double finite(const toml::node& n, const std::string& key, const char* unit) const {
    const double v = number(n, key);
    if (!std::isfinite(v)) fail(n, key, fmt::format("must be a finite number {}", unit));
    return v;
  }

  double positive(const toml::node& n, const std::string& key, const char* unit) const {
    const double v = number(n, key);
    if (!std::isfinite(v) || !(v > 0.0)) fail(n, key, fmt::format("must be a finite number > 0 {}", unit));
    return v;
  }

  double non_negative(const toml::node& n, const std::string& key, const char* unit) const {
    const double v = number(n, key);
    if (!std::isfinite(v) || v < 0.0) fail(n, key, fmt::format("must be a finite number >= 0 {}", unit));
    return v;
  }

  Eigen::Vector3d vec3(const toml::node& n, const std::string& key, const char* unit) const {
    const toml::array* a = n.as_array();
    if (a == nullptr || a->size() != 3) fail(n, key, fmt::format("expected an array of 3 numbers {}", unit));
    Eigen::Vector3d v;
    for (std::size_t i = 0; i < 3; ++i) {
      v[static_cast<Eigen::Index>(i)] = finite(*a->get(i), fmt::format("{}[{}]", key, i), unit);
    }
    return v;
  }

  // A scalar gain (same on every axis) or [kx, ky, kz], each finite and >= 0.
  Eigen::Vector3d gains(const toml::node& n, const std::string& key) const {
    if (n.is_array()) {
      const Eigen::Vector3d v = vec3(n, key, "");
      for (int i = 0; i < 3; ++i) {
        if (v[i] < 0.0) fail(*n.as_array()->get(static_cast<std::size_t>(i)), fmt::format("{}[{}]", key, i), "must be >= 0");
      }
      return v;
    }
    if (!n.is_number()) fail(n, key, "expected a number or an array of 3 numbers");
    return Eigen::Vector3d::Constant(non_negative(n, key, ""));
  }

  bool boolean(const toml::node& n, const std::string& key) const {
    if (const auto* b = n.as_boolean()) return b->get();
    fail(n, key, "expected true or false");
  }

  std::string string(const toml::node& n, const std::string& key) const {
    if (const auto* s = n.as_string()) return s->get();
    fail(n, key, "expected a string");
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

// A value per slider: a number (the same on the three) or [x, y, z]; each finite and >= 0 (> 0
// when strict).
Eigen::Vector3d per_slider(const Reader& rd, const toml::node& n, const std::string& key,
                           const char* unit, bool strict) {
  const auto check = [&](const toml::node& e, const std::string& k) {
    const double v = rd.number(e, k);
    if (!std::isfinite(v) || (strict ? !(v > 0.0) : v < 0.0)) {
      rd.fail(e, k, fmt::format("must be a finite number {} 0 {}", strict ? ">" : ">=", unit));
    }
    return v;
  };
  if (const toml::array* a = n.as_array()) {
    if (a->size() != 3) {
      rd.fail(n, key, fmt::format("expected a number or an array of 3 numbers (x, y, z) {}", unit));
    }
    Eigen::Vector3d v;
    for (std::size_t i = 0; i < 3; ++i) {
      v[static_cast<Eigen::Index>(i)] = check(*a->get(i), fmt::format("{}[{}]", key, i));
    }
    return v;
  }
  if (!n.is_number()) {
    rd.fail(n, key, fmt::format("expected a number or an array of 3 numbers (x, y, z) {}", unit));
  }
  return Eigen::Vector3d::Constant(check(n, key));
}

// The robot's keys of table t, named `section`.<key> ("robot", or "plant" for the plant's own
// robot, which takes the posture of [robot]). The caller checks the table's other keys.
void read_robot_keys(const Reader& rd, const toml::table& t, const std::string& section,
                     RobotParams& r) {
  struct Length {
    const char* key;
    double* value;
  };
  for (const Length& l : {Length{"L", &r.L}, Length{"L1", &r.L1}, Length{"L2", &r.L2}, Length{"D", &r.D}}) {
    if (const toml::node* n = t.get(l.key)) *l.value = rd.positive(*n, section + "." + l.key, "[m]");
  }
  for (const Length& m : {Length{"m1", &r.m1}, Length{"m2", &r.m2}, Length{"m3", &r.m3}, Length{"m4", &r.m4}}) {
    if (const toml::node* n = t.get(m.key)) *m.value = rd.positive(*n, section + "." + m.key, "[kg]");
  }
  const toml::node* g = t.get("g");
  const toml::node* gv = t.get("gravity");
  if (g != nullptr && gv != nullptr) {
    rd.fail(*gv, section + ".gravity",
            fmt::format("give either {0}.g (magnitude along +z, as in the paper) or {0}.gravity "
                        "(a vector), not both",
                        section));
  }
  if (g != nullptr) r.gravity = Eigen::Vector3d(0.0, 0.0, rd.finite(*g, section + ".g", "[m/s^2]"));
  if (gv != nullptr) r.gravity = rd.vec3(*gv, section + ".gravity", "[m/s^2]");
  // The dynamics from the masses or from the base parameters A, B, C, E, never both in one
  // table. Base parameters not given default to those of the table's defaults (for [robot] the
  // paper's masses at this |g|; for [plant] [robot]'s); masses in [plant] replace [robot]'s
  // base parameters (the masses not given are then the paper's).
  const char* mass_key = nullptr;
  const char* base_key = nullptr;
  for (const char* k : {"m1", "m2", "m3", "m4"}) {
    if (mass_key == nullptr && t.get(k) != nullptr) mass_key = k;
  }
  for (const char* k : {"A", "B", "C", "E"}) {
    if (base_key == nullptr && t.get(k) != nullptr) base_key = k;
  }
  if (mass_key != nullptr && base_key != nullptr) {
    rd.fail(*t.get(mass_key), section + "." + mass_key,
            fmt::format("give either the masses m1-m4 or the base parameters A, B, C, E, not both "
                        "({}.{} is set at {})",
                        section, base_key, rd.where(t.get(base_key)->source())));
  }
  if (mass_key != nullptr) r.base.reset();
  if (base_key != nullptr) {
    DynamicBaseParameters b = base_parameters_of(r);
    if (const toml::node* n = t.get("A")) b.A = rd.positive(*n, section + ".A", "[kg]");
    if (const toml::node* n = t.get("B")) b.B = rd.positive(*n, section + ".B", "[kg m^2]");
    if (const toml::node* n = t.get("C")) b.C = rd.finite(*n, section + ".C", "[N m]");
    if (const toml::node* n = t.get("E")) b.E = rd.finite(*n, section + ".E", "[N]");
    r.base = b;
  }
}

// robot.stroke: [min, max] for every slider, or [[min, max], [min, max], [min, max]] (x, y, z),
// each finite with min < max [m].
void read_stroke(const Reader& rd, const toml::node& n, RobotParams& r) {
  const char* expected =
      "expected [min, max] (every slider) or [[min, max], [min, max], [min, max]] (x, y, z) [m]";
  const toml::array* a = n.as_array();
  if (a == nullptr) rd.fail(n, "robot.stroke", expected);
  const auto pair = [&](const toml::node& e, const std::string& key, int slider) {
    const toml::array* p = e.as_array();
    if (p == nullptr || p->size() != 2) rd.fail(e, key, expected);
    const double lo = rd.finite(*p->get(0), key + "[0]", "[m]");
    const double hi = rd.finite(*p->get(1), key + "[1]", "[m]");
    if (!(lo < hi)) {
      rd.fail(e, key, "[min, max]: the minimum must be below the maximum [m]");
    }
    for (int i = slider < 0 ? 0 : slider; i < (slider < 0 ? 3 : slider + 1); ++i) {
      r.stroke_min[i] = lo;
      r.stroke_max[i] = hi;
    }
  };
  if (a->size() == 2 && a->get(0)->is_number()) {
    pair(n, "robot.stroke", -1);
  } else if (a->size() == 3 && a->get(0)->is_array()) {
    for (std::size_t i = 0; i < 3; ++i) {
      pair(*a->get(i), fmt::format("robot.stroke[{}]", i), static_cast<int>(i));
    }
  } else {
    rd.fail(n, "robot.stroke", expected);
  }
}

void read_robot(const Reader& rd, const toml::table& t, RobotParams& r) {
  rd.only_keys(t, "robot", scenario_table_keys("robot"));
  read_robot_keys(rd, t, "robot", r);
  if (const toml::node* n = t.get("stroke")) read_stroke(rd, *n, r);
  if (const toml::node* n = t.get("design_margin")) {
    const double v = rd.non_negative(*n, "robot.design_margin", "");
    if (v >= 1.0) {
      rd.fail(*n, "robot.design_margin", "must be in [0, 1): |sin(th_i1 - th_i2)| never exceeds 1");
    }
    r.design_margin = v;
  }
  if (const toml::node* n = t.get("viscous")) {
    r.viscous = per_slider(rd, *n, "robot.viscous", "[N s/m]", false);
  }
  if (const toml::node* n = t.get("coulomb")) {
    r.coulomb = per_slider(rd, *n, "robot.coulomb", "[N]", false);
  }
  if (const toml::node* p = t.get("posture")) {
    const toml::array* a = p->as_array();
    if (a == nullptr || a->size() != 3) rd.fail(*p, "robot.posture", "expected an array of 3 entries, each +1 or -1");
    for (std::size_t i = 0; i < 3; ++i) {
      const toml::node& e = *a->get(i);
      const std::string key = fmt::format("robot.posture[{}]", i);
      const auto* iv = e.as_integer();
      if (iv == nullptr || (iv->get() != 1 && iv->get() != -1)) rd.fail(e, key, "must be +1 or -1");
      r.posture[i] = static_cast<int>(iv->get());
    }
  }
}

// [trajectory] type = "fourier": center, base_frequency, periods, a, b (FourierTrajectory).
FourierTrajectory read_fourier(const Reader& rd, const toml::table& t, const std::string& table) {
  const std::string pre = table + ".";
  rd.only_keys(t, table, scenario_table_keys("trajectory", "fourier"));
  const FourierTrajectory def;
  Eigen::Vector3d center = def.center();
  double base_frequency = def.base_frequency();
  int periods = def.periods();
  if (const toml::node* n = t.get("center")) center = rd.vec3(*n, pre + "center", "[m]");
  if (const toml::node* n = t.get("base_frequency")) {
    base_frequency = rd.positive(*n, pre + "base_frequency", "[Hz]");
  }
  if (const toml::node* n = t.get("periods")) {
    const auto* i = n->as_integer();
    if (i == nullptr || i->get() < 1 || i->get() > FourierTrajectory::kMaxPeriods) {
      rd.fail(*n, pre + "periods",
              fmt::format("expected a whole number of periods in [1, {}]",
                          FourierTrajectory::kMaxPeriods));
    }
    periods = static_cast<int>(i->get());
  }
  // 3 rows (x, y, z) of N coefficients each [m/s].
  const auto coefficients = [&](const toml::node& n, const char* name) {
    const std::string key = pre + name;
    const toml::array* rows = n.as_array();
    const auto form = [&] {
      return fmt::format("expected 3 arrays (x, y, z) of 1 to {} coefficients each [m/s]",
                         FourierTrajectory::kMaxHarmonics);
    };
    if (rows == nullptr || rows->size() != 3) rd.fail(n, key, form());
    const toml::array* r0 = rows->get(0)->as_array();
    if (r0 == nullptr || r0->empty() || r0->size() > FourierTrajectory::kMaxHarmonics) {
      rd.fail(*rows->get(0), key + "[0]", form());
    }
    FourierTrajectory::Coefficients c(3, static_cast<Eigen::Index>(r0->size()));
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string ki = fmt::format("{}[{}]", key, i);
      const toml::array* r = rows->get(i)->as_array();
      if (r == nullptr || r->size() != r0->size()) {
        rd.fail(*rows->get(i), ki,
                fmt::format("expected an array of {} coefficients [m/s] (as many as {}[0])",
                            r0->size(), key));
      }
      for (std::size_t l = 0; l < r->size(); ++l) {
        c(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(l)) =
            rd.finite(*r->get(l), fmt::format("{}[{}]", ki, l), "[m/s]");
      }
    }
    return c;
  };
  const toml::node* an = t.get("a");
  const toml::node* bn = t.get("b");
  FourierTrajectory::Coefficients a = def.a();
  FourierTrajectory::Coefficients b = def.b();
  if (an != nullptr || bn != nullptr) {
    // One given alone: the other is zero, with as many harmonics.
    if (an != nullptr) a = coefficients(*an, "a");
    if (bn != nullptr) b = coefficients(*bn, "b");
    if (an == nullptr) a = FourierTrajectory::Coefficients::Zero(3, b.cols());
    if (bn == nullptr) b = FourierTrajectory::Coefficients::Zero(3, a.cols());
  }
  try {
    return FourierTrajectory(center, base_frequency, periods, std::move(a), std::move(b));
  } catch (const InputError& e) {
    // Located at the key at fault, else at the table; the class names trajectory.<key>, which
    // in a retimed trajectory's path is trajectory.path.<key>.
    std::string key = e.key();
    if (pre != "trajectory." && key.rfind("trajectory.", 0) == 0) key = pre + key.substr(11);
    const toml::node* n = key.rfind(pre, 0) == 0 ? t.get(key.substr(pre.size())) : nullptr;
    throw InputError(fmt::format("{}: {}", rd.where(n != nullptr ? n->source() : t.source()),
                                 e.what()),
                     key);
  }
}

Trajectory read_trajectory(const Reader& rd, const toml::table& t,
                           const std::string& table = "trajectory");

// [trajectory] type = "retimed": [trajectory.path] (any other type, read as [trajectory] is) and
// [trajectory.timing] (time, s, s_dot, s_ddot: the knots of s(t), RetimedTrajectory).
template <class Required>
Trajectory read_retimed(const Reader& rd, const toml::table& t, const Required& required) {
  rd.only_keys(t, "trajectory", scenario_table_keys("trajectory", "retimed"));
  const toml::node& pn = required("path", "a table [trajectory.path] with the path's type and keys");
  const toml::table* path_table = pn.as_table();
  if (path_table == nullptr) {
    rd.fail(pn, "trajectory.path", "expected a table [trajectory.path] (type and keys of the path)");
  }
  const Trajectory path = read_trajectory(rd, *path_table, "trajectory.path");
  const toml::node& tn =
      required("timing", "a table [trajectory.timing] with arrays time, s, s_dot, s_ddot");
  const toml::table* timing_table = tn.as_table();
  if (timing_table == nullptr) {
    rd.fail(tn, "trajectory.timing", "expected a table [trajectory.timing] (time, s, s_dot, s_ddot)");
  }
  rd.only_keys(*timing_table, "trajectory.timing", scenario_table_keys("trajectory.timing"));
  RetimedTrajectory::Timing timing;
  const auto array = [&](const char* name, const char* unit, std::vector<double>& out) {
    const std::string key = std::string("trajectory.timing.") + name;
    const toml::node* n = timing_table->get(name);
    if (n == nullptr) {
      throw InputError(fmt::format("{}: {} is missing from [trajectory.timing]; expected {} = "
                                   "[...] {}, one value per knot",
                                   rd.where(timing_table->source()), key, name, unit),
                       key);
    }
    const toml::array* a = n->as_array();
    if (a == nullptr) rd.fail(*n, key, fmt::format("expected an array of numbers {}", unit));
    for (std::size_t i = 0; i < a->size(); ++i) {
      out.push_back(rd.finite(*a->get(i), fmt::format("{}[{}]", key, i), unit));
    }
  };
  array("time", "[s]", timing.time);
  array("s", "(the path parameter)", timing.s);
  array("s_dot", "[1/s]", timing.s_dot);
  array("s_ddot", "[1/s^2]", timing.s_ddot);
  try {
    return RetimedTrajectory(path, std::move(timing));
  } catch (const InputError& e) {
    // Located at the array at fault (its element when named), else at [trajectory.timing].
    const std::string& key = e.key();
    const std::string prefix = "trajectory.timing.";
    const toml::node* n = nullptr;
    if (key.rfind(prefix, 0) == 0) n = timing_table->get(key.substr(prefix.size()));
    throw InputError(fmt::format("{}: {}",
                                 rd.where(n != nullptr ? n->source() : timing_table->source()),
                                 e.what()),
                     key);
  }
}

Trajectory read_trajectory(const Reader& rd, const toml::table& t, const std::string& table) {
  const std::string pre = table + ".";
  std::string type = "circle";
  if (const toml::node* n = t.get("type")) {
    type = rd.string(*n, pre + "type");
    const bool top = table == "trajectory";
    if (type != "circle" && type != "line" && type != "waypoints" && type != "spline" &&
        type != "fourier" && (type != "retimed" || !top)) {
      rd.fail(*n, pre + "type",
              top ? "expected \"circle\", \"line\", \"waypoints\", \"spline\", \"fourier\" or "
                    "\"retimed\""
                  : "expected \"circle\", \"line\", \"waypoints\", \"spline\" or \"fourier\" (a "
                    "retimed trajectory's path is not itself retimed)");
    }
  }
  // A missing key is reported at the [trajectory] table that lacks it, with the type that
  // requires it and the form it takes.
  const auto required = [&](const char* key, const char* form) -> const toml::node& {
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      const toml::node* type_node = t.get("type");
      throw InputError(
          fmt::format("{}: {}{} is required for type = \"{}\"{} and missing from this "
                      "[{}] table; expected {} = {}",
                      rd.where(t.source()), pre, key, type,
                      type_node != nullptr ? " (" + rd.where(type_node->source()) + ")" : "",
                      table, key, form),
          pre + key);
    }
    return *n;
  };
  if (type == "retimed") return read_retimed(rd, t, required);
  if (type == "circle") {
    rd.only_keys(t, table, scenario_table_keys("trajectory", "circle"));
    CircleTrajectory c;
    if (const toml::node* n = t.get("center")) c.center = rd.vec3(*n, pre + "center", "[m]");
    if (const toml::node* n = t.get("radius")) c.radius = rd.positive(*n, pre + "radius", "[m]");
    if (const toml::node* n = t.get("omega")) c.omega = rd.finite(*n, pre + "omega", "[rad/s]");
    if (const toml::node* n = t.get("phase")) c.phase = rd.finite(*n, pre + "phase", "[rad]");
    if (const toml::node* n = t.get("duration")) c.duration = rd.positive(*n, pre + "duration", "[s]");
    return c;
  }
  if (type == "line") {
    rd.only_keys(t, table, scenario_table_keys("trajectory", "line"));
    LineTrajectory l;
    l.start = rd.vec3(required("start", "[x, y, z] [m]"), pre + "start", "[m]");
    l.end = rd.vec3(required("end", "[x, y, z] [m]"), pre + "end", "[m]");
    l.duration =
        rd.positive(required("duration", "a number > 0 [s]"), pre + "duration", "[s]");
    return l;
  }
  if (type == "fourier") return read_fourier(rd, t, table);
  rd.only_keys(t, table, scenario_table_keys("trajectory", type));
  const toml::node& pn = required("points", "[[x, y, z], ...] [m], at least 2");
  const toml::array* pa = pn.as_array();
  if (pa == nullptr || pa->size() < 2) {
    rd.fail(pn, pre + "points", "expected an array of at least 2 points [x, y, z] [m]");
  }
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < pa->size(); ++i) {
    points.push_back(rd.vec3(*pa->get(i), fmt::format("{}points[{}]", pre, i), "[m]"));
  }
  const toml::node* sd = t.get("segment_duration");
  const toml::node* ds = t.get("durations");
  if ((sd == nullptr) == (ds == nullptr)) {
    throw InputError(fmt::format("{}: {} needs exactly one of trajectory.segment_duration "
                                 "(one value for every segment) or trajectory.durations (one per "
                                 "segment)",
                                 rd.where(t.source()),
                                 type == "spline" ? "a spline" : "waypoints"),
                     pre + "durations");
  }
  std::vector<double> durations;
  if (sd != nullptr) {
    durations.assign(points.size() - 1, rd.positive(*sd, pre + "segment_duration", "[s]"));
  } else {
    const toml::array* da = ds->as_array();
    if (da == nullptr || da->size() != points.size() - 1) {
      rd.fail(*ds, pre + "durations",
              fmt::format("expected an array of {} durations [s], one per segment", points.size() - 1));
    }
    for (std::size_t i = 0; i < da->size(); ++i) {
      durations.push_back(rd.positive(*da->get(i), fmt::format("{}durations[{}]", pre, i), "[s]"));
    }
  }
  if (type == "spline") return SplineTrajectory(std::move(points), std::move(durations));
  return WaypointTrajectory(std::move(points), std::move(durations));
}

// An array of the ten base parameters (identification/regressor.hpp's order), each finite.
BaseParameters read_parameters(const Reader& rd, const toml::node& n, const std::string& key) {
  const toml::array* a = n.as_array();
  if (a == nullptr || a->size() != static_cast<std::size_t>(kNumBaseParameters)) {
    rd.fail(n, key,
            "expected an array of 10 numbers, one per base parameter: A [kg], B [kg m^2], C [N m], "
            "E [N], viscous x, y, z [N s/m], coulomb x, y, z [N]");
  }
  BaseParameters v;
  for (int j = 0; j < kNumBaseParameters; ++j) {
    v[j] = rd.finite(*a->get(static_cast<std::size_t>(j)), fmt::format("{}[{}]", key, j), "");
  }
  return v;
}

void read_controller(const Reader& rd, const toml::table& t, ControllerParams& c) {
  // The keys of the type named (the paper's four by default).
  std::string name = controller_name(c.type);
  if (const toml::node* n = t.get("type")) {
    name = rd.string(*n, "controller.type");
    const auto type = controller_from_name(name);
    if (!type) {
      rd.fail(*n, "controller.type",
              "expected \"pd\", \"pd_gravity\", \"pd_feedforward\", \"computed_torque\", "
              "\"adaptive\", \"sliding_mode\" or \"anfis_pd\"");
    }
    c.type = *type;
  }
  if (c.type == ControllerType::adaptive) {
    rd.only_keys(t, "controller", scenario_table_keys("controller", controller_name(c.type)));
    c.lambda = Eigen::Vector3d::Constant(25.0);
    c.kd = Eigen::Vector3d::Constant(250.0);
    AdaptiveParams& a = c.adaptive;
    a = AdaptiveParams{};
    if (const toml::node* n = t.get("gain")) {
      a.gain = read_parameters(rd, *n, "controller.gain");
      for (int j = 0; j < kNumBaseParameters; ++j) {
        if ((*a.gain)[j] < 0.0) {
          rd.fail(*n->as_array()->get(static_cast<std::size_t>(j)),
                  fmt::format("controller.gain[{}]", j), "must be >= 0 (0: not adapted)");
        }
      }
    }
    if (const toml::node* n = t.get("initial_estimates")) {
      a.initial = read_parameters(rd, *n, "controller.initial_estimates");
    }
    if (const toml::node* n = t.get("lower_bounds")) a.lower = read_parameters(rd, *n, "controller.lower_bounds");
    if (const toml::node* n = t.get("upper_bounds")) a.upper = read_parameters(rd, *n, "controller.upper_bounds");
    if (const toml::node* n = t.get("dead_zone")) a.dead_zone = rd.non_negative(*n, "controller.dead_zone", "[m/s]");
  } else if (c.type == ControllerType::sliding_mode) {
    rd.only_keys(t, "controller", scenario_table_keys("controller", controller_name(c.type)));
    c.lambda = Eigen::Vector3d::Constant(25.0);
    c.kd = Eigen::Vector3d::Constant(100.0);
    SlidingModeParams& m = c.sliding_mode;
    m = SlidingModeParams{};
    if (const toml::node* n = t.get("rho")) m.rho = rd.gains(*n, "controller.rho");
    if (const toml::node* n = t.get("eta")) m.eta = rd.gains(*n, "controller.eta");
    if (const toml::node* n = t.get("phi")) m.phi = rd.gains(*n, "controller.phi");
  } else {
    rd.only_keys(t, "controller", scenario_table_keys("controller", controller_name(c.type)));
    // Gains default to the paper's Table 3 values for the chosen controller (anfis_pd: PD's).
    const PaperTable3Row& row =
        paper_table3_row(c.type == ControllerType::anfis_pd ? ControllerType::pd : c.type);
    c.kp = Eigen::Vector3d::Constant(row.kp);
    c.kd = Eigen::Vector3d::Constant(row.kd);
    if (const toml::node* n = t.get("kp")) c.kp = rd.gains(*n, "controller.kp");
  }
  if (const toml::node* n = t.get("kd")) c.kd = rd.gains(*n, "controller.kd");
  if (c.type == ControllerType::adaptive || c.type == ControllerType::sliding_mode) {
    if (const toml::node* n = t.get("lambda")) {
      c.lambda = rd.gains(*n, "controller.lambda");
      for (int i = 0; i < 3; ++i) {
        if (!(c.lambda[i] > 0.0)) {
          const toml::node& at = n->is_array() ? *n->as_array()->get(static_cast<std::size_t>(i)) : *n;
          rd.fail(at, fmt::format("controller.lambda[{}]", i), "must be > 0 [1/s]");
        }
      }
    }
    // The law's equivalent position gain (F holds K_D e' + K_D lambda e), for reports and warnings.
    c.kp = c.lambda.cwiseProduct(c.kd);
  }
  if (const toml::node* n = t.get("friction_compensation")) {
    c.friction_compensation = rd.boolean(*n, "controller.friction_compensation");
  }
  if (const toml::node* n = t.get("friction_velocity")) {
    const auto v = friction_velocity_from_name(rd.string(*n, "controller.friction_velocity"));
    if (!v) rd.fail(*n, "controller.friction_velocity", "expected \"desired\" or \"measured\"");
    c.friction_velocity = *v;
  }
  if (const toml::node* n = t.get("friction_smoothing")) {
    c.friction_smoothing =
        rd.positive(*n, "controller.friction_smoothing", "[m/s] (v_eps of tanh(v / v_eps))");
  }
  // The ANFIS networks, read now so that a bad file is reported at its key. Other laws ignore
  // the key (an override of controller.type may leave it behind).
  c.anfis_model.clear();
  c.anfis.reset();
  if (const toml::node* n = t.get("anfis_model"); n != nullptr && c.type == ControllerType::anfis_pd) {
    const std::string file = rd.string(*n, "controller.anfis_model");
    if (file.empty()) rd.fail(*n, "controller.anfis_model", "expected the path of a model file");
    std::filesystem::path p(file);
    if (p.is_relative()) p = std::filesystem::path(rd.source()).parent_path() / p;
    std::error_code ec;
    const std::filesystem::path abs = std::filesystem::absolute(p, ec);
    if (!ec) p = abs;
    p = p.lexically_normal();
    try {
      c.anfis = std::make_shared<const AnfisFeedforward>(read_anfis_model(p));
    } catch (const InputError& e) {
      rd.fail(*n, "controller.anfis_model", e.what());
    }
    c.anfis_model = p.string();
  }
}

void read_simulation(const Reader& rd, const toml::table& t, SimulationOptions& s) {
  rd.only_keys(t, "simulation", scenario_table_keys("simulation"));
  if (const toml::node* n = t.get("dt")) s.dt = rd.positive(*n, "simulation.dt", "[s]");
  if (const toml::node* n = t.get("sample_rate")) s.sample_rate = rd.positive(*n, "simulation.sample_rate", "[Hz]");
  if (const toml::node* n = t.get("settle_time")) s.settle_time = rd.non_negative(*n, "simulation.settle_time", "[s]");
  if (const toml::node* n = t.get("settle_band")) s.settle_band = rd.positive(*n, "simulation.settle_band", "[m]");
  if (const toml::node* n = t.get("control_rate")) s.control_rate = rd.non_negative(*n, "simulation.control_rate", "[Hz] (0 = continuous)");
  if (const toml::node* n = t.get("duration")) s.duration = rd.positive(*n, "simulation.duration", "[s]");
  if (const toml::node* n = t.get("initial_position")) s.initial_position = rd.vec3(*n, "simulation.initial_position", "[m]");
  if (const toml::node* n = t.get("initial_velocity")) s.initial_velocity = rd.vec3(*n, "simulation.initial_velocity", "[m/s]");
  if (const toml::node* n = t.get("singularity_margin")) {
    const double v = rd.non_negative(*n, "simulation.singularity_margin", "");
    if (v >= 1.0) rd.fail(*n, "simulation.singularity_margin", "must be in [0, 1): |sin(th_i1 - th_i2)| never exceeds 1");
    s.singularity_margin = v;
  }
}

void read_friction(const Reader& rd, const toml::table& t, FrictionParams& f) {
  rd.only_keys(t, "plant.friction", scenario_table_keys("plant.friction"));
  if (const toml::node* n = t.get("model")) {
    const std::string name = rd.string(*n, "plant.friction.model");
    if (name == "stribeck") {
      f.model = FrictionModel::stribeck;
    } else if (name == "lugre") {
      f.model = FrictionModel::lugre;
    } else {
      rd.fail(*n, "plant.friction.model", "expected \"stribeck\" or \"lugre\"");
    }
  }
  const auto read = [&](const char* name, Eigen::Vector3d& v, const char* unit, bool strict) {
    if (const toml::node* n = t.get(name)) {
      v = per_slider(rd, *n, std::string("plant.friction.") + name, unit, strict);
    }
  };
  read("coulomb", f.coulomb, "[N]", false);
  f.breakaway = f.coulomb;  // default: no Stribeck peak
  read("breakaway", f.breakaway, "[N]", false);
  read("viscous", f.viscous, "[N s/m]", false);
  read("breakaway_velocity", f.breakaway_velocity, "[m/s]", true);
  for (const char* name : {"bristle_stiffness", "bristle_damping"}) {
    const toml::node* n = t.get(name);
    if (n != nullptr && f.model != FrictionModel::lugre) {
      rd.fail(*n, std::string("plant.friction.") + name,
              "a parameter of the LuGre model: set plant.friction.model = \"lugre\"");
    }
  }
  read("bristle_stiffness", f.bristle_stiffness, "[N/m]", true);
  read("bristle_damping", f.bristle_damping, "[N s/m]", false);
  if (const toml::node* n = t.get("breakaway")) {
    for (int i = 0; i < 3; ++i) {
      if (f.breakaway[i] < f.coulomb[i]) {
        const toml::array* a = n->as_array();
        rd.fail(a != nullptr ? *a->get(static_cast<std::size_t>(i)) : *n,
                a != nullptr ? fmt::format("plant.friction.breakaway[{}]", i)
                             : std::string("plant.friction.breakaway"),
                fmt::format("must be >= plant.friction.coulomb = {} N on slider {} (breakaway is "
                            "the peak, Coulomb the level the force falls to; equal: no Stribeck "
                            "peak)",
                            f.coulomb[i], "xyz"[i]));
      }
    }
  }
}

void read_plant_actuators(const Reader& rd, const toml::table& t, ActuatorParams& a) {
  rd.only_keys(t, "plant.actuators", scenario_table_keys("plant.actuators"));
  if (const toml::node* n = t.get("time_constant")) {
    a.time_constant = rd.non_negative(*n, "plant.actuators.time_constant", "[s] (0: no lag)");
  }
  if (const toml::node* n = t.get("delay")) {
    a.delay = rd.non_negative(*n, "plant.actuators.delay", "[s] (0: no delay)");
  }
}

void read_plant(const Reader& rd, const toml::table& t, const RobotParams& model, PlantSpec& p,
                ActuatorParams& actuators) {
  rd.only_keys(t, "plant", scenario_table_keys("plant"));
  if (const toml::node* n = t.get("type")) {
    const auto kind = plant_kind_from_name(rd.string(*n, "plant.type"));
    if (!kind) rd.fail(*n, "plant.type", "expected \"model\" or \"mujoco\"");
    p.kind = *kind;
  }
  if (const toml::node* n = t.get("link2")) {
    const auto link2 = link2_mass_from_name(rd.string(*n, "plant.link2"));
    if (!link2) rd.fail(*n, "plant.link2", "expected \"lumped\" or \"rod\"");
    p.link2 = *link2;
  }
  bool robot_keys = false;
  for (const char* k : {"L", "L1", "L2", "D", "m1", "m2", "m3", "m4", "A", "B", "C", "E", "g",
                        "gravity"}) {
    robot_keys = robot_keys || t.get(k) != nullptr;
  }
  if (robot_keys) {
    RobotParams r = model;  // each key defaults to [robot]'s
    read_robot_keys(rd, t, "plant", r);
    // Equal to the model: the same plant as without the keys (and the same results, bit for bit).
    if (r != model) p.robot = r;
  }
  if (const toml::table* f = rd.section(t, "friction")) read_friction(rd, *f, p.friction);
  if (const toml::table* a = rd.section(t, "actuators")) read_plant_actuators(rd, *a, actuators);
}

void read_sensors(const Reader& rd, const toml::table& t, SensorParams& s) {
  rd.only_keys(t, "sensors", scenario_table_keys("sensors"));
  if (const toml::node* n = t.get("position_resolution")) {
    s.position_resolution = rd.non_negative(*n, "sensors.position_resolution", "[m] (0: none)");
  }
  if (const toml::node* n = t.get("position_noise")) {
    s.position_noise = rd.non_negative(*n, "sensors.position_noise", "[m] (0: none)");
  }
  if (const toml::node* n = t.get("seed")) {
    const auto* i = n->as_integer();
    if (i == nullptr || i->get() < 0) rd.fail(*n, "sensors.seed", "expected an integer >= 0");
    s.seed = static_cast<std::uint64_t>(i->get());
  }
  if (const toml::node* n = t.get("velocity")) {
    const std::string name = rd.string(*n, "sensors.velocity");
    if (name == "exact") {
      s.velocity = VelocitySensing::exact;
    } else if (name == "difference") {
      s.velocity = VelocitySensing::difference;
    } else {
      rd.fail(*n, "sensors.velocity", "expected \"exact\" or \"difference\"");
    }
  }
  if (const toml::node* n = t.get("velocity_cutoff")) {
    s.velocity_cutoff = rd.non_negative(*n, "sensors.velocity_cutoff", "[Hz] (0: no filter)");
  }
}

// The node a dotted key ("simulation.dt", "plant.friction.coulomb[1]", "trajectory") points
// at, for locating a message: the deepest node of the path that the file has (the array, when
// the key indexes one).
const toml::node* find_node(const toml::table& root, const std::string& key) {
  if (key.empty()) return nullptr;
  const toml::node* at = nullptr;
  const toml::table* table = &root;
  std::size_t begin = 0;
  while (table != nullptr && begin <= key.size()) {
    const std::size_t dot = key.find('.', begin);
    std::string part = key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
    const bool indexed = part.find('[') != std::string::npos;
    part = part.substr(0, part.find('['));
    const toml::node* n = table->get(part);
    if (n == nullptr) return at;
    at = n;
    if (indexed || dot == std::string::npos) return at;
    table = n->as_table();
    begin = dot + 1;
  }
  return at;
}

// The node of `section.key` when the file sets it, else nullptr (no fallback to the section).
const toml::node* written(const toml::table& root, const char* section, const char* key) {
  const toml::node* sec = root.get(section);
  return sec != nullptr && sec->is_table() ? sec->as_table()->get(key) : nullptr;
}

// The run's duration and the key it comes from, for a message: "4 s (trajectory.duration, the
// default)", "2 s (simulation.duration, sc.toml:5:12)".
std::string duration_origin(const Reader& rd, const toml::table& root, const Scenario& sc) {
  if (sc.simulation.duration) {
    return fmt::format("{} s (simulation.duration, {})", *sc.simulation.duration,
                       rd.where(written(root, "simulation", "duration")->source()));
  }
  const double d = sc.trajectory.duration();
  for (const char* key : {"duration", "segment_duration", "durations"}) {
    if (const toml::node* n = written(root, "trajectory", key)) {
      return fmt::format("{} s (trajectory.{}, {})", d, key, rd.where(n->source()));
    }
  }
  return fmt::format("{} s (trajectory.duration, the default)", d);
}

// simulation.sample_rate, when it is what makes the run's duration no whole number of sample
// periods: plan_simulation blames the duration, but a sample_rate of 0.001 (Hz taken for a
// period in seconds) on the paper's 4 s circle is the sample rate's fault. The rule: the file
// sets sample_rate, and either its period is longer than the whole run, or the duration would
// be a whole number of periods at the default 1000 Hz (or comes from no key of the file), so
// only the rate breaks it. Otherwise the duration stays at fault. Returns nullopt when the
// rule does not apply.
std::optional<InputError> blame_sample_rate(const Reader& rd, const toml::table& root,
                                            const Scenario& sc, const InputError& e) {
  const toml::node* rate = written(root, "simulation", "sample_rate");
  if (rate == nullptr || (e.key() != "trajectory.duration" && e.key() != "simulation.duration")) {
    return std::nullopt;
  }
  const SimulationOptions& o = sc.simulation;
  const double duration = o.duration ? *o.duration : sc.trajectory.duration();
  const double period = 1.0 / o.sample_rate;
  if (!std::isfinite(duration) || !(duration > 0.0) || integer_ratio(duration, period)) {
    return std::nullopt;  // not a matter of whole periods (non-positive, or too many samples)
  }
  const bool duration_written =
      o.duration || written(root, "trajectory", "duration") ||
      written(root, "trajectory", "segment_duration") || written(root, "trajectory", "durations");
  const double default_period = 1.0 / SimulationOptions{}.sample_rate;
  const std::string head = fmt::format("{}: simulation.sample_rate = {} Hz",
                                       rd.where(rate->source()), Reader::show(*rate));
  if (period > duration * (1.0 + 1e-9)) {
    return InputError(
        fmt::format("{}: the sample period 1/sample_rate = {} s is longer than the run, {}; "
                    "sample_rate is in Hz (samples per second): expected at least {} Hz, such "
                    "that the run is a whole number of sample periods",
                    head, period, duration_origin(rd, root, sc), 1.0 / duration),
        "simulation.sample_rate");
  }
  const bool whole_at_default = integer_ratio(duration, default_period).has_value();
  if (duration_written && !whole_at_default) return std::nullopt;
  const bool default_fits = whole_at_default && integer_ratio(default_period, o.dt).has_value();
  return InputError(
      fmt::format("{}: the run, {}, is not a whole number of sample periods 1/sample_rate = {} s; "
                  "expected a rate at which sample_rate x duration is a whole number{}",
                  head, duration_origin(rd, root, sc), period,
                  default_fits ? fmt::format(" (such as the default {} Hz)", 1.0 / default_period)
                               : std::string()),
      "simulation.sample_rate");
}

// Lengths out of scale. The paper's robot (Table 1) has L/D = 0.115, L1/D = 0.547 and
// L2/D = 0.408. Robots of other proportions are fine, but a length 20 times or more off its
// paper proportion to the frame D is all but surely a unit mistake (L1 = 500 meaning 500 mm):
// those are factors of 25.4 (inches for mm), 39.4 (inches for m), 100 (cm), 1000 (mm). D is the
// reference, the frame the trajectory is given in; when both links, left at the paper's values,
// are out of scale with a D the file sets, D is the one off.
//
// When the trajectory (or the initial position) is unreachable or singular, and the lengths the
// file sets are the cause, the message points at them:
// - a length out of scale, when putting it in the paper's proportion makes the scenario valid:
//   the message names it (file:line:col, value, its ratio to D and the paper's);
// - else, when the paper's four lengths make the scenario valid: the lengths set, each with
//   its line, at the one farthest from the paper's proportion.
// Otherwise the trajectory stays at fault, with a note naming any length out of scale.
struct Length {
  const char* name;
  double RobotParams::*field;
};
constexpr Length kLengths[] = {{"L", &RobotParams::L}, {"L1", &RobotParams::L1},
                               {"L2", &RobotParams::L2}, {"D", &RobotParams::D}};
constexpr double kOutOfScale = 20.0;

// Whether a variant of a rejected scenario (the message's proposed fix) passes validation, by a
// quick reachability check (an eighth of the points), so that explaining a rejection costs at
// most a quarter of a validation more.
bool scenario_valid(const Scenario& sc) {
  try {
    validate_scenario(sc, true, kMaxTrajectoryChecks / 8);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

std::optional<InputError> blame_robot_lengths(const Reader& rd, const toml::table& root,
                                              const Scenario& sc, const InputError& e) {
  if (e.key() != "trajectory" && e.key() != "simulation.initial_position") return std::nullopt;
  const RobotParams paper;
  const RobotParams& r = sc.robot;
  // Ratio of each length to D, over the paper's (1 for the paper's proportions); D's is 1.
  const auto proportion = [&](const Length& l) {
    return (r.*l.field / r.D) / (paper.*l.field / paper.D);
  };
  const auto off = [](double ratio) { return std::abs(std::log(ratio)); };
  const Length* worst_set = nullptr;  // the length set farthest from the paper's proportion
  std::vector<const Length*> out_set, out_default;
  for (const Length& l : kLengths) {
    const bool set = written(root, "robot", l.name) != nullptr;
    const double p = proportion(l);
    if (set && (worst_set == nullptr || off(p) > off(proportion(*worst_set)))) worst_set = &l;
    if (off(p) < std::log(kOutOfScale)) continue;
    (set ? out_set : out_default).push_back(&l);
  }
  if (worst_set == nullptr) return std::nullopt;  // the file sets no length
  const auto is_out_default = [&](const Length& l) {
    return std::find(out_default.begin(), out_default.end(), &l) != out_default.end();
  };
  const bool d_off = out_set.empty() && written(root, "robot", "D") != nullptr &&
                     is_out_default(kLengths[1]) && is_out_default(kLengths[2]);
  if (d_off) out_set = {&kLengths[3]};
  const auto where_set = [&](const Length& l) {
    return rd.where(written(root, "robot", l.name)->source());
  };
  std::string scale;  // "robot.L1 = 500 m is out of scale: ..." for each length out of scale
  std::string fixes;  // "L1 = 0.5 m": the same lengths in the paper's proportion
  Scenario fixed = sc;
  for (const Length* l : out_set) {
    const double in_proportion =
        d_off ? paper.D * r.L1 / paper.L1 : paper.*l->field / paper.D * r.D;
    fixed.robot.*l->field = in_proportion;
    const Length& versus = d_off ? kLengths[1] : *l;
    scale += fmt::format(
        "{}robot.{} = {} m is out of scale: {}/D = {:.4g} where the paper's robot has {:.4g} "
        "(lengths are in metres)",
        scale.empty() ? "" : "; ", l->name, r.*l->field, versus.name, r.*versus.field / r.D,
        paper.*versus.field / paper.D);
    fixes += fmt::format("{}{} = {:.4g} m", fixes.empty() ? "" : " and ", l->name, in_proportion);
  }
  if (!out_set.empty() && scenario_valid(fixed)) {
    return InputError(
        fmt::format("{}: {}; with {}, {}; with {} (the paper's proportion) the scenario is "
                    "valid",
                    where_set(*out_set.front()), scale, out_set.size() > 1 ? "them" : "it",
                    e.what(), fixes),
        std::string("robot.") + out_set.front()->name);
  }
  Scenario with_paper_lengths = sc;
  for (const Length& l : kLengths) with_paper_lengths.robot.*l.field = paper.*l.field;
  if (scenario_valid(with_paper_lengths)) {
    std::string set;
    for (const Length& l : kLengths) {
      if (written(root, "robot", l.name) == nullptr) continue;
      set += fmt::format("{}robot.{} = {} m ({})", set.empty() ? "" : ", ", l.name, r.*l.field,
                         where_set(l));
    }
    return InputError(
        fmt::format("{}: the robot's lengths {} cannot follow the scenario's motion, which the "
                    "paper's L, L1, L2 and D can{}: {}",
                    where_set(*worst_set), set, scale.empty() ? "" : " (" + scale + ")", e.what()),
        std::string("robot.") + worst_set->name);
  }
  if (scale.empty()) return std::nullopt;
  const toml::node* n = find_node(root, e.key());
  return InputError(fmt::format("{}: {} (note: {})", n != nullptr ? rd.where(n->source())
                                                                  : rd.source(),
                                e.what(), scale),
                    e.key());
}

}  // namespace

Scenario parse_scenario(std::string_view text, const std::string& source) {
  return parse_scenario(text, source, {});
}

Scenario parse_scenario(std::string_view text, const std::string& source,
                        const std::vector<Override>& overrides, bool check_uncertainty) {
  ScenarioChecks checks;
  checks.uncertainty = check_uncertainty;
  return parse_scenario(text, source, overrides, checks);
}

Scenario parse_scenario(std::string_view text, const std::string& source,
                        const std::vector<Override>& overrides, const ScenarioChecks& checks) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: invalid TOML: {}", source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  const Reader rd(source);
  Scenario sc;
  sc.source = source;
  sc.notes = apply_overrides(root, overrides);
  rd.only_keys(root, "", scenario_table_keys(""));
  if (const toml::table* t = rd.section(root, "uncertainty")) {
    sc.uncertainty = read_uncertainty(*t, [&](const toml::source_region& r) { return rd.where(r); });
  }
  if (const toml::table* t = rd.section(root, "robot")) read_robot(rd, *t, sc.robot);
  if (const toml::table* t = rd.section(root, "actuators")) {
    rd.only_keys(*t, "actuators", scenario_table_keys("actuators"));
    if (const toml::node* n = t->get("max_speed")) {
      sc.actuators.max_speed = per_slider(rd, *n, "actuators.max_speed", "[m/s]", true);
    }
    if (const toml::node* n = t->get("max_force")) {
      const double v = rd.number(*n, "actuators.max_force");
      if (std::isnan(v) || !(v > 0.0)) rd.fail(*n, "actuators.max_force", "must be > 0 [N] (inf: no limit)");
      sc.actuators.max_force = v;
    }
  }
  if (const toml::table* t = rd.section(root, "plant")) {
    read_plant(rd, *t, sc.robot, sc.plant, sc.actuators);
  }
  if (const toml::table* t = rd.section(root, "trajectory")) sc.trajectory = read_trajectory(rd, *t);
  {
    const toml::table* t = rd.section(root, "controller");
    static const toml::table empty;  // a copy would lose the source positions
    read_controller(rd, t != nullptr ? *t : empty, sc.controller);
  }
  if (const toml::table* t = rd.section(root, "simulation")) read_simulation(rd, *t, sc.simulation);
  if (const toml::table* t = rd.section(root, "sensors")) read_sensors(rd, *t, sc.simulation.sensors);
  try {
    try {
      validate_scenario(sc, checks.reachability, checks.max_trajectory_checks);
    } catch (const InputError& e) {
      // Point at the key the file sets that is at fault, else at the one validation names.
      if (auto blamed = blame_sample_rate(rd, root, sc, e)) throw *blamed;
      if (auto blamed = blame_robot_lengths(rd, root, sc, e)) throw *blamed;
      const toml::node* n = find_node(root, e.key());
      const std::string loc = n != nullptr ? rd.where(n->source()) : source;
      throw InputError(fmt::format("{}: {}", loc, e.what()), e.key());
    }
  } catch (const InputError& e) {
    // A whole-scenario failure located in the file, with overrides of that section: name them.
    std::string origins;
    const std::string section = e.key().substr(0, e.key().find_first_of(".["));
    for (const Override& o : overrides) {
      if (!o.path.empty() && o.path[0] == section && std::string(e.what()).find(o.origin) == std::string::npos) {
        origins += (origins.empty() ? "" : ", ") + o.origin;
      }
    }
    if (origins.empty()) throw;
    throw InputError(fmt::format("{}: {}", origins, e.what()), e.key());
  }
  if (checks.uncertainty && !sc.uncertainty.empty()) {
    // Each entry at its centre, alone: its key and value, and the scenario they make, without
    // the reachability, which the file as written has passed and which a key that cannot move it
    // keeps. The entries that can move it are checked together at their centres, by a quick
    // check (an eighth of the points): a Monte Carlo checks each draw in full, so this is a
    // warning ahead of the runs whose cost stays one validation whatever the number of entries.
    ScenarioChecks alone;
    alone.uncertainty = false;
    alone.reachability = false;
    std::vector<Override> together = overrides;
    std::string moving, first_origin;
    const std::vector<double> centres = sc.uncertainty.centres();
    for (std::size_t i = 0; i < centres.size(); ++i) {
      const Distribution& d = sc.uncertainty.entries[i];
      const std::string at = d.relative_to.empty()
                                 ? (d.kind == DistributionKind::uniform ? "midpoint" : "centre")
                                 : fmt::format("centre relative to \"{}\"", d.relative_to);
      std::vector<Override> with = overrides;
      // A relative entry with its references at their centres: the values it is drawn with.
      for (std::size_t r = sc.uncertainty.reference.empty() ? i : sc.uncertainty.reference[i];
           r < centres.size() && r != i; r = sc.uncertainty.reference[r]) {
        const Distribution& ref = sc.uncertainty.entries[r];
        with.push_back(make_override(ref.key, toml_float(centres[r]),
                                     fmt::format("{} ([uncertainty] \"{}\" at its centre {})",
                                                 ref.origin, ref.key, toml_float(centres[r]))));
      }
      with.push_back(make_override(d.key, toml_float(centres[i]),
                                   fmt::format("{} ([uncertainty] \"{}\" at its {} {})", d.origin,
                                               d.key, at, toml_float(centres[i]))));
      parse_scenario(text, source, with, alone);
      if (!key_keeps_reachability(d.key)) {
        if (moving.empty()) first_origin = d.origin;
        together.push_back(with.back());
        moving += fmt::format("{}\"{}\" = {}", moving.empty() ? "" : ", ", d.key,
                              toml_float(centres[i]));
      }
    }
    if (together.size() > overrides.size()) {
      ScenarioChecks quick;
      quick.uncertainty = false;
      quick.max_trajectory_checks = kMaxTrajectoryChecks / 8;
      try {
        parse_scenario(text, source, together, quick);
      } catch (const InputError& e) {
        throw InputError(fmt::format("{}: [uncertainty] at the centres of its entries that move "
                                     "the robot or the motion ({}) fails: {}",
                                     first_origin, moving, e.what()),
                         e.key());
      }
    }
  }
  return sc;
}

Scenario load_scenario(const std::filesystem::path& path, const std::vector<Override>& overrides) {
  return parse_scenario(read_scenario_text(path), path.string(), overrides);
}

std::string read_scenario_text(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(fmt::format("{}: is a directory, expected a scenario file (TOML)", path.string()));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(fmt::format("{}: cannot open the scenario file ({})", path.string(),
                                 std::filesystem::exists(path, ec) ? "permission denied or unreadable"
                                                                   : "no such file"));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool key_keeps_reachability(const std::string& key) {
  const std::vector<std::string> path = parse_key_path(key, key);
  if (path.empty()) return false;
  const std::string& section = path[0];
  if (section == "controller" || section == "actuators" || section == "sensors") return true;
  if (section == "simulation") return path.size() == 2 && path[1] == "settle_band";
  const auto is_mass_or_gravity = [](const std::string& k) {
    return k == "m1" || k == "m2" || k == "m3" || k == "m4" || k == "g" || k == "gravity";
  };
  if (section == "robot") return path.size() == 2 && is_mass_or_gravity(path[1]);
  if (section == "plant" && path.size() >= 2) {
    if (path[1] == "friction" || path[1] == "actuators") return true;
    return path.size() == 2 && is_mass_or_gravity(path[1]);
  }
  return false;
}

std::int64_t check_scenario_trajectory(const Scenario& sc, std::int64_t max_checks) {
  const Model model(sc.robot);
  const RobotParams& real = sc.plant.robot_for(sc.robot);
  const bool same_geometry = real.L == sc.robot.L && real.L1 == sc.robot.L1 &&
                             real.L2 == sc.robot.L2 && real.D == sc.robot.D &&
                             real.posture == sc.robot.posture;
  if (sc.plant.robot && !same_geometry) {
    // The real robot must follow the motion too: its lengths (or elbows) differ from the
    // model's, and they alone decide the reach and the singularities.
    const Model plant_model(real);
    return check_trajectory(model, sc.trajectory, sc.simulation, &plant_model, max_checks);
  }
  return check_trajectory(model, sc.trajectory, sc.simulation, nullptr, max_checks);
}

void validate_scenario(const Scenario& sc) { validate_scenario(sc, true); }

void validate_scenario(const Scenario& sc, bool check_reachability,
                       std::int64_t max_trajectory_checks) {
  const Model model(sc.robot);
  validate(sc.controller);
  // What the adaptive law's settings need of the model (its box against its theta).
  if (sc.controller.type == ControllerType::adaptive) adaptive_settings(model, sc.controller);
  validate(sc.actuators);
  validate(sc.plant);
  delay_steps(sc.actuators, sc.simulation.dt);
  if (!check_reachability) {
    // What check_trajectory would derive from the options alone (plan_simulation's errors).
    (void)plan_simulation(sc.simulation, sc.trajectory.duration());
    return;
  }
  check_scenario_trajectory(sc, max_trajectory_checks);
  if (sc.plant.kind == PlantKind::mujoco && sc.plant.robot_for(sc.robot).base) {
    throw InputError(fmt::format("plant.type = mujoco: MuJoCo's model needs the masses m1-m4, and "
                                 "the plant's robot is given by base parameters A, B, C, E{}; "
                                 "set the plant's masses in [plant] or use plant.type = \"model\"",
                                 sc.plant.robot ? "" : " (those of [robot])"),
                     "plant.type");
  }
}

std::string describe_real_robot(const Scenario& sc) {
  std::vector<std::string> parts;
  const auto v3 = [](const Eigen::Vector3d& v) {
    return v.x() == v.y() && v.y() == v.z() ? fmt::format("{}", v.x())
                                            : fmt::format("[{}, {}, {}]", v.x(), v.y(), v.z());
  };
  if (sc.plant.robot) {
    const RobotParams& r = *sc.plant.robot;
    const RobotParams& m = sc.robot;
    std::string d;
    const auto diff = [&](const char* name, double a, double b, const char* unit) {
      if (a != b) d += fmt::format("{}{} = {} {} (model {})", d.empty() ? "" : ", ", name, a, unit, b);
    };
    diff("L", r.L, m.L, "m");
    diff("L1", r.L1, m.L1, "m");
    diff("L2", r.L2, m.L2, "m");
    diff("D", r.D, m.D, "m");
    if (!r.base && !m.base) {
      diff("m1", r.m1, m.m1, "kg");
      diff("m2", r.m2, m.m2, "kg");
      diff("m3", r.m3, m.m3, "kg");
      diff("m4", r.m4, m.m4, "kg");
    } else {
      // One or both given by base parameters: compare A, B, C, E.
      const DynamicBaseParameters rb = base_parameters_of(r), mb = base_parameters_of(m);
      diff("A", rb.A, mb.A, "kg");
      diff("B", rb.B, mb.B, "kg m^2");
      diff("C", rb.C, mb.C, "N m");
      diff("E", rb.E, mb.E, "N");
      if (!r.base) d += (d.empty() ? "" : ", ") + std::string("from its masses");
    }
    if (r.gravity != m.gravity) d += (d.empty() ? "" : ", ") + std::string("gravity differs");
    parts.push_back("its own robot: " + d);
  }
  const FrictionParams& f = sc.plant.friction;
  if (f.any()) {
    parts.push_back(fmt::format("{} friction: coulomb {} N, breakaway {} N, viscous {} N s/m",
                                f.model == FrictionModel::lugre ? "LuGre" : "Stribeck",
                                v3(f.coulomb), v3(f.breakaway), v3(f.viscous)));
  }
  if (sc.actuators.dynamic()) {
    parts.push_back(fmt::format("actuators: lag {} s, delay {} s", sc.actuators.time_constant,
                                sc.actuators.delay));
  }
  const SensorParams& se = sc.simulation.sensors;
  if (!se.exact()) {
    std::string d;
    if (se.position_resolution > 0.0) d += fmt::format("encoders of {} m", se.position_resolution);
    if (se.position_noise > 0.0) {
      d += fmt::format("{}noise of {} m (seed {})", d.empty() ? "" : ", ", se.position_noise, se.seed);
    }
    if (se.velocity == VelocitySensing::difference) {
      d += fmt::format("{}velocity by difference{}", d.empty() ? "" : ", ",
                       se.velocity_cutoff > 0.0 ? fmt::format(", low-passed at {} Hz", se.velocity_cutoff)
                                                : std::string());
    }
    parts.push_back("sensors: " + d);
  }
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : "; ") + p;
  return out;
}

// A trajectory's keys as [trajectory] takes them (a retimed one with its path and timing).
static nlohmann::json trajectory_json(const Trajectory& trajectory) {
  using nlohmann::json;
  const auto vec = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json tr;
  tr["type"] = trajectory.type_name();
  std::visit(
      [&](const auto& t) {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, CircleTrajectory>) {
          tr["center"] = vec(t.center);
          tr["radius"] = t.radius;
          tr["omega"] = t.omega;
          tr["phase"] = t.phase;
          tr["duration"] = t.duration;
        } else if constexpr (std::is_same_v<T, LineTrajectory>) {
          tr["start"] = vec(t.start);
          tr["end"] = vec(t.end);
          tr["duration"] = t.duration;
        } else if constexpr (std::is_same_v<T, FourierTrajectory>) {
          tr["center"] = vec(t.center());
          tr["base_frequency"] = t.base_frequency();
          tr["periods"] = t.periods();
          const auto rows = [](const FourierTrajectory::Coefficients& c) {
            json m = json::array();
            for (Eigen::Index i = 0; i < 3; ++i) {
              json r = json::array();
              for (Eigen::Index l = 0; l < c.cols(); ++l) r.push_back(c(i, l));
              m.push_back(r);
            }
            return m;
          };
          tr["a"] = rows(t.a());
          tr["b"] = rows(t.b());
        } else if constexpr (std::is_same_v<T, RetimedTrajectory>) {
          tr["path"] = trajectory_json(t.path());
          const RetimedTrajectory::Timing& g = t.timing();
          tr["timing"] = {{"time", g.time}, {"s", g.s}, {"s_dot", g.s_dot}, {"s_ddot", g.s_ddot}};
        } else {
          json pts = json::array();
          for (const auto& p : t.points()) pts.push_back(vec(p));
          tr["points"] = pts;
          tr["durations"] = t.durations();
        }
      },
      trajectory.variant());
  return tr;
}

nlohmann::json scenario_to_json(const Scenario& sc) {
  using nlohmann::json;
  const auto vec = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json j;
  j["source"] = sc.source;
  const auto robot = [&](const RobotParams& r) {
    json out{{"L", r.L}, {"L1", r.L1}, {"L2", r.L2}, {"D", r.D}, {"gravity", vec(r.gravity)},
             {"posture", json::array({r.posture[0], r.posture[1], r.posture[2]})}};
    if (r.base) {
      out["A"] = r.base->A;
      out["B"] = r.base->B;
      out["C"] = r.base->C;
      out["E"] = r.base->E;
    } else {
      out["m1"] = r.m1;
      out["m2"] = r.m2;
      out["m3"] = r.m3;
      out["m4"] = r.m4;
    }
    // The model's friction, written when it has some (the echo of a scenario without is as it was).
    if ((r.viscous.array() != 0.0).any() || (r.coulomb.array() != 0.0).any()) {
      out["viscous"] = vec(r.viscous);
      out["coulomb"] = vec(r.coulomb);
    }
    return out;
  };
  j["robot"] = robot(sc.robot);
  // The design limits, written when set (the echo of a scenario without them is as it was).
  if (has_stroke(sc.robot)) {
    json stroke = json::array();
    for (int i = 0; i < 3; ++i) stroke.push_back({sc.robot.stroke_min[i], sc.robot.stroke_max[i]});
    j["robot"]["stroke"] = stroke;
  }
  if (sc.robot.design_margin) j["robot"]["design_margin"] = *sc.robot.design_margin;
  j["actuators"] = {{"max_force", std::isfinite(sc.actuators.max_force)
                                      ? json(sc.actuators.max_force)
                                      : json("inf")}};
  if (sc.actuators.max_speed.allFinite()) j["actuators"]["max_speed"] = vec(sc.actuators.max_speed);
  j["trajectory"] = trajectory_json(sc.trajectory);
  const ControllerParams& c = sc.controller;
  if (c.type == ControllerType::adaptive) {
    // Every setting resolved on the controller's model.
    const AdaptiveSettings a = adaptive_settings(Model(sc.robot), c);
    const auto par = [](const BaseParameters& v) {
      return std::vector<double>(v.data(), v.data() + kNumBaseParameters);
    };
    j["controller"] = {{"type", controller_name(c.type)},  {"lambda", vec(c.lambda)},
                       {"kd", vec(c.kd)},                  {"gain", par(a.gain)},
                       {"initial_estimates", par(a.initial)}, {"lower_bounds", par(a.lower)},
                       {"upper_bounds", par(a.upper)},     {"dead_zone", a.dead_zone}};
  } else if (c.type == ControllerType::sliding_mode) {
    const SlidingModeSettings m = sliding_mode_settings(Model(sc.robot), c);
    j["controller"] = {{"type", controller_name(c.type)}, {"lambda", vec(c.lambda)},
                       {"kd", vec(c.kd)},                 {"rho", vec(m.rho)},
                       {"eta", vec(m.eta)},               {"phi", vec(m.phi)}};
  } else {
    j["controller"] = {{"type", controller_name(c.type)},
                       {"kp", vec(c.kp)},
                       {"kd", vec(c.kd)}};
  }
  if (sc.controller.friction_compensation) {  // written when on (else as it was)
    j["controller"]["friction_compensation"] = true;
    j["controller"]["friction_velocity"] = friction_velocity_name(sc.controller.friction_velocity);
    j["controller"]["friction_smoothing"] = sc.controller.friction_smoothing;
  }
  if (!sc.controller.anfis_model.empty()) j["controller"]["anfis_model"] = sc.controller.anfis_model;
  const SimulationOptions& s = sc.simulation;
  json sim = {{"dt", s.dt},
              {"sample_rate", s.sample_rate},
              {"settle_time", s.settle_time},
              {"settle_band", s.settle_band},
              {"control_rate", s.control_rate},
              {"duration", s.duration ? *s.duration : sc.trajectory.duration()},
              {"singularity_margin", s.singularity_margin}};
  // Defaults: at rest at the trajectory's start.
  sim["initial_position"] = vec(s.start_position(sc.trajectory));
  sim["initial_velocity"] = vec(s.start_velocity());
  j["simulation"] = sim;
  // The real robot: its own parameters (each [robot]'s unless [plant] sets it), friction and
  // actuator dynamics.
  const FrictionParams& f = sc.plant.friction;
  json friction = {{"model", friction_model_name(f.model)},
                   {"coulomb", vec(f.coulomb)},
                   {"breakaway", vec(f.breakaway)},
                   {"viscous", vec(f.viscous)},
                   {"breakaway_velocity", vec(f.breakaway_velocity)}};
  if (f.model == FrictionModel::lugre) {
    friction["bristle_stiffness"] = vec(f.bristle_stiffness);
    friction["bristle_damping"] = vec(f.bristle_damping);
  }
  json plant = robot(sc.plant.robot_for(sc.robot));
  plant.erase("posture");  // always [robot]'s
  plant.erase("viscous");  // the model's belief; the plant's friction is [plant.friction]
  plant.erase("coulomb");
  plant["type"] = plant_kind_name(sc.plant.kind);
  plant["link2"] = link2_mass_name(sc.plant.link2);
  plant["friction"] = friction;
  plant["actuators"] = {{"time_constant", sc.actuators.time_constant},
                        {"delay", sc.actuators.delay}};
  j["plant"] = plant;
  const SensorParams& se = sc.simulation.sensors;
  j["sensors"] = {{"position_resolution", se.position_resolution},
                  {"position_noise", se.position_noise},
                  {"seed", se.seed},
                  {"velocity", velocity_sensing_name(se.velocity)},
                  {"velocity_cutoff", se.velocity_cutoff}};
  if (!sc.uncertainty.empty()) {
    json u = json::object();
    for (const Distribution& d : sc.uncertainty.entries) {
      u[d.key] = {{distribution_name(d.kind),
                   std::vector<double>(d.p.begin(), d.p.begin() + static_cast<std::ptrdiff_t>(d.parameter_count()))}};
      if (!d.relative_to.empty()) u[d.key]["relative_to"] = d.relative_to;
    }
    if (!sc.uncertainty.correlations.empty()) {
      json c = json::array();
      for (const Correlation& k : sc.uncertainty.correlations) c.push_back({k.a, k.b, k.rho});
      u["correlation"] = c;
    }
    j["uncertainty"] = u;
  }
  return j;
}

}  // namespace cpmsim

namespace cpmsim {

namespace {

// A key as TOML writes it: bare when it can be, else a basic string (JSON's escapes are TOML's).
std::string toml_key(const std::string& key) {
  const bool bare = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '-';
  });
  return bare ? key : nlohmann::json(key).dump();
}

// A value of the scenario's JSON as TOML: JSON's numbers (shortest round-trip form), strings,
// booleans and arrays are TOML's; the unlimited force "inf" is TOML's inf.
std::string toml_value(const std::string& key, const nlohmann::json& v) {
  if (key == "max_force" && v.is_string() && v.get<std::string>() == "inf") return "inf";
  return v.dump();
}

void write_toml_table(const std::string& header, const nlohmann::json& table, std::string& out) {
  out += "[" + header + "]\n";
  for (const auto& [key, value] : table.items()) {
    if (!value.is_object()) out += toml_key(key) + " = " + toml_value(key, value) + "\n";
  }
  for (const auto& [key, value] : table.items()) {
    if (value.is_object()) write_toml_table(header + "." + toml_key(key), value, out);
  }
}

}  // namespace

std::string scenario_to_toml(const Scenario& scenario) {
  nlohmann::json j = scenario_to_json(scenario);
  // Keys whose default follows another key are left out when at that default, so that the file
  // means what the scenario does under [uncertainty]'s draws and --set too: the run's duration
  // and start (the trajectory's), the breakaway force (coulomb), and the plant's robot keys that
  // are [robot]'s.
  nlohmann::json& sim = j["simulation"];
  if (!scenario.simulation.duration) sim.erase("duration");
  if (!scenario.simulation.initial_position) sim.erase("initial_position");
  if (!scenario.simulation.initial_velocity) sim.erase("initial_velocity");
  nlohmann::json& friction = j["plant"]["friction"];
  if (friction["breakaway"] == friction["coulomb"]) friction.erase("breakaway");
  nlohmann::json& plant = j["plant"];
  const nlohmann::json& robot = j["robot"];
  const RobotParams real = scenario.plant.robot_for(scenario.robot);
  const bool same_kind = real.base.has_value() == scenario.robot.base.has_value();
  for (const char* k : {"L", "L1", "L2", "D", "gravity", "m1", "m2", "m3", "m4", "A", "B", "C", "E"}) {
    if (!plant.contains(k)) continue;
    const bool mass_key = std::string(k).size() == 2 && k[0] == 'm';
    const bool base_key = std::string(k).size() == 1 && std::string("ABCE").find(k[0]) != std::string::npos;
    const bool keep_kind = !same_kind && (mass_key || base_key);  // all of the plant's own kind
    if (!scenario.plant.robot || (!keep_kind && robot.contains(k) && plant[k] == robot[k])) {
      plant.erase(k);
    }
  }
  std::string out;
  for (const char* section : {"robot", "actuators", "plant", "trajectory", "controller",
                              "simulation", "sensors", "uncertainty"}) {
    if (!j.contains(section)) continue;
    if (!out.empty()) out += "\n";
    write_toml_table(section, j.at(section), out);
  }
  return out;
}

}  // namespace cpmsim
