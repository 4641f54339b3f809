#include "cpmsim/output/report.hpp"

#include <array>
#include <cctype>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/json.hpp"
#include "cpmsim/io/output.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/output/documents.hpp"
#include "cpmsim/version.hpp"
#include "report_page.hpp"

#ifndef CPMSIM_REPORT_ASSETS_DIR
#define CPMSIM_REPORT_ASSETS_DIR ""
#endif
// Where an installed cpmsim keeps the assets, relative to the folder of the executable (e.g.
// "../share/cpmsim/report-assets"; cmake/report.cmake), or absolute; empty: none installed.
#ifndef CPMSIM_INSTALLED_REPORT_ASSETS
#define CPMSIM_INSTALLED_REPORT_ASSETS ""
#endif

namespace cpmsim {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kThreeJs = "three/build/three.min.js";
constexpr const char* kOrbitControlsJs = "three/examples/js/controls/OrbitControls.js";
constexpr const char* kUplotJs = "uplot/dist/uPlot.iife.min.js";
constexpr const char* kUplotCss = "uplot/dist/uPlot.min.css";

json vec_json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }


std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("report assets: cannot read {}", path.string()));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Version of an npm package in the assets folder, from its package.json ("unknown" without one).
std::string package_version(const fs::path& assets_dir, const std::string& package) {
  const fs::path manifest = assets_dir / package / "package.json";
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) return "unknown";
  try {
    const json j = json::parse(read_text(manifest));
    return j.value("version", "unknown");
  } catch (const json::exception&) {
    return "unknown";
  }
}

// Replaces every case-insensitive occurrence of `needle` (lower case) in s with `with`.
std::string replace_all_icase(const std::string& s, const std::string& needle,
                              const std::string& with) {
  std::string out;
  out.reserve(s.size());
  std::size_t i = 0;
  while (i < s.size()) {
    bool match = i + needle.size() <= s.size();
    for (std::size_t k = 0; match && k < needle.size(); ++k) {
      match = std::tolower(static_cast<unsigned char>(s[i + k])) == needle[k];
    }
    if (match) {
      out += with;
      i += needle.size();
    } else {
      out += s[i++];
    }
  }
  return out;
}

// Text that can stand inside <script>: "</script" and "<!--" cannot end or confuse the element.
// Both only occur inside string, regex or template literals, where the escaped forms mean the
// same.
std::string script_safe(const std::string& js) {
  return replace_all_icase(replace_all_icase(js, "</script", "<\\/script"), "<!--", "<\\!--");
}

std::string style_safe(const std::string& css) {
  return replace_all_icase(css, "</style", "<\\/style");
}

// JSON that can stand inside <script type="application/json">: '<' only occurs in strings,
// where \u003c is the same character.
std::string json_safe(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// ---- compact columns ---------------------------------------------------------------------
// A numeric column is embedded as {"type", "n", "base64"} (the layout is documented at
// report_data in report.hpp): times as raw little-endian float64, every other column rounded to
// float32 and coded as the second differences of order-preserving integer keys, zigzag-mapped
// and written as LEB128 varints. A smooth signal sampled finely has second differences of a
// few units in its last place, so most samples take one byte.

std::string base64(const std::string& bytes) {
  static const char digits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t w = (std::uint32_t(std::uint8_t(bytes[i])) << 16) |
                            (std::uint32_t(std::uint8_t(bytes[i + 1])) << 8) |
                            std::uint32_t(std::uint8_t(bytes[i + 2]));
    out += digits[(w >> 18) & 63];
    out += digits[(w >> 12) & 63];
    out += digits[(w >> 6) & 63];
    out += digits[w & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const std::uint32_t w = (std::uint32_t(std::uint8_t(bytes[i])) << 16) |
                            (two ? std::uint32_t(std::uint8_t(bytes[i + 1])) << 8 : 0u);
    out += digits[(w >> 18) & 63];
    out += digits[(w >> 12) & 63];
    out += two ? digits[(w >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

json float64_column(const std::vector<double>& v) {
  std::string bytes;
  bytes.reserve(8 * v.size());
  for (double x : v) {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    for (int k = 0; k < 8; ++k) bytes += static_cast<char>((b >> (8 * k)) & 0xff);
  }
  return {{"type", "float64"}, {"n", v.size()}, {"base64", base64(bytes)}};
}

// The float32 nearest to v, or NaN when v is not finite or beyond the float32 range.
float to_float32(double v) {
  if (!std::isfinite(v) || std::abs(v) > double(std::numeric_limits<float>::max())) {
    return std::numeric_limits<float>::quiet_NaN();
  }
  return static_cast<float>(v);
}

// Key of a float32 that orders as the floats do: its bits for +0 and above, the complement of
// its magnitude's bits below (-0 -> 0xffffffff, i.e. -1).
std::uint32_t float32_key(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return (b & 0x80000000u) ? ~(b & 0x7fffffffu) : b;
}

json float32_column(const std::vector<double>& v) {
  std::string bytes;
  bytes.reserve(v.size() + v.size() / 4);
  std::uint32_t key1 = 0;  // key of the previous sample (0 before the first)
  std::uint32_t key2 = 0;  // and of the one before
  for (double x : v) {
    const std::uint32_t key = float32_key(to_float32(x));
    const std::uint32_t d2 = key - 2u * key1 + key2;  // modulo 2^32
    std::uint32_t z = (d2 << 1) ^ (0u - (d2 >> 31));  // zigzag: small magnitudes, small codes
    while (z >= 0x80u) {
      bytes += static_cast<char>((z & 0x7fu) | 0x80u);
      z >>= 7;
    }
    bytes += static_cast<char>(z);
    key2 = key1;
    key1 = key;
  }
  return {{"type", "float32-delta2"}, {"n", v.size()}, {"base64", base64(bytes)}};
}

template <class F>
std::vector<double> gather(std::size_t n, F&& value) {
  std::vector<double> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = value(k);
  return out;
}

// The trace's columns under the names of trace_to_csv. Velocities and the desired motion are
// left out: the page shows the errors, and q_d = q + e.
json trace_json(const Trace& tr) {
  const std::size_t n = tr.size();
  json j;
  j["t"] = float64_column(tr.t);
  const char* axis[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    j[axis[i]] = float32_column(gather(n, [&](std::size_t k) { return tr.q[k][i]; }));
  }
  for (int i = 0; i < 3; ++i) {  // the sliders' speeds, for the force-speed plots
    j[fmt::format("v{}", axis[i])] =
        float32_column(gather(n, [&](std::size_t k) { return tr.qd[k][i]; }));
  }
  for (int i = 0; i < 3; ++i) {
    j[fmt::format("e_{}", axis[i])] =
        float32_column(gather(n, [&](std::size_t k) { return tr.e[k][i]; }));
  }
  for (int i = 0; i < 3; ++i) {
    j[fmt::format("edot_{}", axis[i])] =
        float32_column(gather(n, [&](std::size_t k) { return tr.edot[k][i]; }));
  }
  for (int i = 0; i < 3; ++i) {
    j[fmt::format("F_{}", axis[i])] =
        float32_column(gather(n, [&](std::size_t k) { return tr.force[k][i]; }));
  }
  // The sliders' friction, when the plant has any (a plot of its own).
  const bool friction = std::any_of(tr.friction.begin(), tr.friction.end(),
                                    [](const Eigen::Vector3d& f) { return !f.isZero(0.0); });
  if (friction) {
    for (int i = 0; i < 3; ++i) {
      j[fmt::format("F_fric_{}", axis[i])] =
          float32_column(gather(n, [&](std::size_t k) { return tr.friction[k][i]; }));
    }
  }
  for (int i = 0; i < 3; ++i) {
    j[fmt::format("th{}1", i + 1)] =
        float32_column(gather(n, [&](std::size_t k) { return tr.angles[k].theta1[i]; }));
    j[fmt::format("th{}2", i + 1)] =
        float32_column(gather(n, [&](std::size_t k) { return tr.angles[k].theta2[i]; }));
  }
  // Saturation flags as a bit mask: bit i set when actuator i was saturated.
  j["sat"] = float32_column(gather(n, [&](std::size_t k) {
    const auto& s = tr.saturated[k];
    return double(int(s[0]) | (int(s[1]) << 1) | (int(s[2]) << 2));
  }));
  return j;
}

// Geometry for drawing the limbs from q and the passive angles, taken from the kinematics:
// A_i = slider_origin + slider_axis * q, M_i = A_i + L1 (cos th_i1 u + sin th_i1 v),
// B_i = M_i + L2 (cos th_i2 u + sin th_i2 v).
json model_json(const Model& model) {
  json j;
  j["L"] = model.L();
  j["L1"] = model.L1();
  j["L2"] = model.L2();
  j["D"] = model.D();
  j["gravity"] = vec_json(model.gravity());
  j["posture"] = json::array({model.posture()[0], model.posture()[1], model.posture()[2]});
  // A_i is affine in q and independent of the passive angles: read it off joint_positions.
  const KinematicsData no_angles;
  const JointPositions at_zero = joint_positions(model, Eigen::Vector3d::Zero(), no_angles);
  json limbs = json::array();
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d slider_axis = Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) {
      const JointPositions at_unit = joint_positions(model, Eigen::Vector3d::Unit(c), no_angles);
      slider_axis += at_unit.A.col(i) - at_zero.A.col(i);
    }
    limbs.push_back({{"slider_origin", vec_json(at_zero.A.col(i))},
                     {"slider_axis", vec_json(slider_axis)},
                     {"u_axis", vec_json(limb_plane_to_base(i, Eigen::Vector2d::UnitX()))},
                     {"v_axis", vec_json(limb_plane_to_base(i, Eigen::Vector2d::UnitY()))}});
  }
  j["limbs"] = limbs;
  return j;
}

// q_d and the inverse-dynamics forces F_d = M q_d_ddot + G q_d_dot + K at the trace's sample
// times (the paper's Fig. 10); NaN (null in the page) where the model cannot be evaluated.
json desired_json(const Model& model, const Trajectory& trajectory,
                  const SimulationOptions& options) {
  const SimulationPlan plan = plan_simulation(options, trajectory.duration());
  const std::size_t n = plan.samples;
  std::vector<double> t(n);
  std::vector<TrajectoryPoint> ref(n);
  std::vector<Eigen::Vector3d> force(n);
  std::vector<bool> valid(n);
  DynamicsData data;
  for (std::size_t k = 0; k < n; ++k) {
    // The simulator's sample times: step index times dt.
    t[k] = static_cast<double>(static_cast<std::int64_t>(k) * plan.steps_per_sample) * options.dt;
    ref[k] = trajectory.at(t[k]);
    valid[k] = inverse_dynamics(model, ref[k].q, ref[k].qd, ref[k].qdd, data, force[k]) ==
                   KinematicsStatus::ok &&
               force[k].allFinite();
  }
  json j;
  j["t"] = float64_column(t);
  const char* axis[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    j[fmt::format("{}_d", axis[i])] =
        float32_column(gather(n, [&](std::size_t k) { return ref[k].q[i]; }));
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 3; ++i) {
    j[fmt::format("F_{}", axis[i])] =
        float32_column(gather(n, [&](std::size_t k) { return valid[k] ? force[k][i] : nan; }));
  }
  return j;
}

}  // namespace

const std::vector<std::string>& report_asset_files() {
  static const std::vector<std::string> files{kThreeJs, kOrbitControlsJs, kUplotJs, kUplotCss};
  return files;
}

namespace {

// The installed assets beside the running executable (/proc/self/exe, its symlinks resolved),
// when that folder exists; else empty.
fs::path installed_report_assets_dir() {
  const fs::path relative(CPMSIM_INSTALLED_REPORT_ASSETS);
  if (relative.empty()) return {};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return {};
  const fs::path dir = (exe.parent_path() / relative).lexically_normal();
  return fs::is_directory(dir, ec) ? dir : fs::path();
}

}  // namespace

fs::path report_assets_dir(const fs::path& override_dir) {
  if (!override_dir.empty()) return override_dir;
  const char* env = std::getenv("CPMSIM_REPORT_ASSETS");
  if (env != nullptr && *env != '\0') return fs::path(env);
  fs::path installed = installed_report_assets_dir();
  if (!installed.empty()) return installed;
  return fs::path(CPMSIM_REPORT_ASSETS_DIR);
}

void check_report_assets(const fs::path& dir) {
  if (dir.empty()) {
    throw InputError(
        "report assets: no folder given and none configured at build time; set "
        "CPMSIM_REPORT_ASSETS or --report-assets to a node_modules folder made by `npm ci` in "
        "cpmsim's web/ folder");
  }
  for (const std::string& f : report_asset_files()) {
    const fs::path p = dir / f;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      throw InputError(fmt::format(
          "report assets: {} not found; install them with `npm ci` in cpmsim's web/ folder "
          "(scripts/build.sh does), or set CPMSIM_REPORT_ASSETS or --report-assets to the "
          "node_modules folder that has them",
          p.string()));
    }
  }
}

json report_data(const ReportInput& input) {
  if (input.model == nullptr) throw InputError("report: no model given");
  if (input.runs.empty()) throw InputError("report: no runs to show");
  for (const ReportRun& r : input.runs) {
    if (r.result == nullptr) throw InputError(fmt::format("report: run '{}' has no result", r.label));
  }
  const Model& model = *input.model;
  Scenario sc;
  sc.robot = model.params();
  sc.trajectory = input.trajectory;
  sc.controller = input.runs.front().controller;
  sc.simulation = input.options;
  const json scenario = scenario_to_json(sc);

  json j;
  j["schema"] = "cpmsim-report/2";
  j["title"] = input.title;
  j["description"] = input.description;
  j["model"] = model_json(model);
  j["robot"] = scenario["robot"];
  j["trajectory"] = scenario["trajectory"];
  j["simulation"] = scenario["simulation"];
  j["desired"] = desired_json(model, input.trajectory, input.options);
  json runs = json::array();
  for (const ReportRun& r : input.runs) {
    const SimulationResult& res = *r.result;
    json run;
    run["label"] = r.label;
    run["controller"] = controller_name(r.controller.type);
    run["kp"] = vec_json(r.controller.kp);
    run["kd"] = vec_json(r.controller.kd);
    run["max_force"] = finite_or_null(r.actuators.max_force);
    run["status"] = status_to_json(res.status);
    run["complete"] = res.trace.complete;
    run["metrics"] = metrics_to_json(res.metrics);
    const MoveReport moves =
        measure_moves(res.trace, input.trajectory, input.options.settle_band);
    run["moves"] = moves_to_json(moves);
    run["settle_band"] = moves.band;
    run["cycle_time"] = moves.cycle_time ? json(*moves.cycle_time) : json(nullptr);
    run["saturated_evaluations"] = res.saturated_evaluations;
    run["controller_evaluations"] = res.controller_evaluations;
    if (r.paper) {
      const PaperTable3Row& p = *r.paper;
      run["paper"] = {{"kp", p.kp},
                      {"kd", p.kd},
                      {"position_rsme", p.position_rsme},
                      {"velocity_rsme", p.velocity_rsme},
                      {"error_spec", p.error_spec ? json(*p.error_spec) : json(nullptr)}};
    } else {
      run["paper"] = nullptr;
    }
    run["trace"] = trace_json(res.trace);
    const std::vector<std::string>& names = res.trace.state_names;
    if (!names.empty()) {
      run["state_names"] = names;
      const std::size_t n = res.trace.size();
      for (std::size_t i = 0; i < names.size(); ++i) {
        run["trace"][names[i]] =
            float32_column(gather(n, [&](std::size_t k) { return res.trace.state_at(k, i); }));
      }
      // The estimates of the adaptive law are theta_hat, in the base parameters' order.
      if (r.true_parameters && names.size() == static_cast<std::size_t>(kNumBaseParameters)) {
        json truth = json::object();
        for (std::size_t i = 0; i < names.size(); ++i) truth[names[i]] = (*r.true_parameters)[static_cast<int>(i)];
        run["true_state"] = truth;
      }
    }
    if (r.joint_forces != nullptr) {
      const std::vector<JointForces>& f = r.joint_forces->samples;
      json norm = json::object();
      for (int i = 0; i < 3; ++i) {
        const std::string limb = std::to_string(i + 1);
        norm["A" + limb] = float32_column(gather(f.size(), [&](std::size_t k) { return f[k].A.col(i).norm(); }));
        norm["M" + limb] = float32_column(gather(f.size(), [&](std::size_t k) { return f[k].M.col(i).norm(); }));
        norm["B" + limb] = float32_column(gather(f.size(), [&](std::size_t k) { return f[k].B.col(i).norm(); }));
      }
      run["joint_forces"] = {{"peaks", joint_force_peaks_to_json(r.joint_forces->peaks)},
                             {"norm", std::move(norm)}};
    }
    runs.push_back(std::move(run));
  }
  j["runs"] = std::move(runs);
  if (!input.study.is_null()) j["study"] = input.study;
  if (!input.compare.is_null()) j["compare"] = input.compare;
  j["tool_version"] = version();
  j["command"] = input.command;
  return j;
}

namespace {

// The page around `data`: the libraries of assets_dir (none when assets_dir is empty: a page
// that draws without them), the page's script and style, all inlined.
std::string render_page(const std::string& title, json data, const fs::path& assets_dir) {
  const bool libraries = !assets_dir.empty();
  std::string three, orbit, uplot, uplot_css;
  if (libraries) {
    data["libraries"] = {{"three", package_version(assets_dir, "three")},
                         {"uplot", package_version(assets_dir, "uplot")}};
    three = read_text(assets_dir / kThreeJs);
    orbit = read_text(assets_dir / kOrbitControlsJs);
    uplot = read_text(assets_dir / kUplotJs);
    uplot_css = read_text(assets_dir / kUplotCss);
  }

  std::string html;
  const std::string payload =
      json_safe(data.dump(-1, ' ', false, json::error_handler_t::replace));
  html.reserve(payload.size() + three.size() + orbit.size() + uplot.size() + 100000);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += fmt::format("<meta name=\"generator\" content=\"cpmsim {}\">\n", version());
  html += "<title>" + html_escape(title) + "</title>\n";
  if (libraries) html += "<style>\n" + style_safe(uplot_css) + "\n</style>\n";
  html += "<style>\n" + style_safe(detail::report_page_style()) + "\n</style>\n";
  html += "</head>\n<body>\n";
  html += "<noscript>This report draws its plots and 3D view with JavaScript; please enable "
          "it.</noscript>\n";
  html += "<div id=\"app\"></div>\n";
  html += "<script type=\"application/json\" id=\"cpmsim-data\">" + payload + "</script>\n";
  if (libraries) {
    html += "<script>\n" + script_safe(three) + "\n</script>\n";
    html += "<script>\n" + script_safe(orbit) + "\n</script>\n";
    html += "<script>\n" + script_safe(uplot) + "\n</script>\n";
  }
  html += "<script>\n" + script_safe(detail::report_page_script()) + "\n</script>\n";
  html += "</body>\n</html>\n";
  return html;
}

// The robot's geometry as the scenario file has it (report_data's "robot").
json robot_json(const RobotParams& robot) {
  Scenario sc;
  sc.robot = robot;
  return scenario_to_json(sc)["robot"];
}

// Grid index of a usable point along axis a: q = box_min + h (i, j, k) + h / 2 exactly (the
// arithmetic of compute_workspace), or -1 when q is not such a centre.
std::int64_t grid_index(const WorkspaceResult& w, const Eigen::Vector3d& q, int a) {
  const double h = w.resolution;
  const double guess = std::round((q[a] - w.box_min[a]) / h - 0.5);
  if (!(guess >= 0.0 && guess < static_cast<double>(w.cells[static_cast<std::size_t>(a)]))) return -1;
  const double lo = w.box_min[a] + h * guess;
  return lo + 0.5 * h == q[a] ? static_cast<std::int64_t>(guess) : -1;
}

// The points' permutation that has axis a fastest, then a + 1, then a + 2 (modulo 3): order[m]
// is the grid-order index of the m-th point (a = 0: grid order itself).
std::vector<std::size_t> axis_order(const std::vector<std::array<std::int64_t, 3>>& idx, int a) {
  std::vector<std::size_t> order(idx.size());
  for (std::size_t m = 0; m < order.size(); ++m) order[m] = m;
  const int b = (a + 1) % 3;
  const int c = (a + 2) % 3;
  std::sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
    const auto& u = idx[p];
    const auto& v = idx[q];
    if (u[c] != v[c]) return u[c] < v[c];
    if (u[b] != v[b]) return u[b] < v[b];
    return u[a] < v[a];
  });
  return order;
}

// Column v in the order of orders[a] (the axes' permutations) that codes it shortest: a smooth
// measure's second differences are smallest along the axis it varies least along (K_x along y,
// K_y along x: about a third of the bytes of x-fastest order). Sets `axis` to the one chosen.
json shortest_column(const std::vector<double>& v,
                     const std::array<std::vector<std::size_t>, 3>& orders, int& axis) {
  json best;
  std::size_t best_size = std::numeric_limits<std::size_t>::max();
  for (int a = 0; a < 3; ++a) {
    json c = float32_column(
        gather(v.size(), [&](std::size_t m) { return v[orders[static_cast<std::size_t>(a)][m]]; }));
    const std::size_t size = c["base64"].get_ref<const std::string&>().size();
    if (size < best_size) {
      best_size = size;
      best = std::move(c);
      axis = a;
    }
  }
  return best;
}

json workspace_points_json(const WorkspaceResult& w) {
  const WorkspacePoints& p = w.points;
  const std::size_t n = p.size();
  // Runs of consecutive cubes along x: a new run wherever the next point is not the next cube.
  std::vector<double> ri, rj, rk, rn;
  std::vector<std::array<std::int64_t, 3>> grid(n);
  std::int64_t prev = -1;  // flat index i + nx (j + ny k) of the previous point
  for (std::size_t m = 0; m < n; ++m) {
    std::array<std::int64_t, 3>& idx = grid[m];
    for (int a = 0; a < 3; ++a) {
      idx[a] = grid_index(w, p.q[m], a);
      if (idx[a] < 0) {
        throw InputError(fmt::format(
            "workspace report: point {} ({}, {}, {}) m is not the centre of a cube of the grid "
            "(box_min ({}, {}, {}) m, resolution {} m)",
            m, p.q[m].x(), p.q[m].y(), p.q[m].z(), w.box_min.x(), w.box_min.y(), w.box_min.z(),
            w.resolution));
      }
    }
    const std::int64_t flat = idx[0] + w.cells[0] * (idx[1] + w.cells[1] * idx[2]);
    if (flat <= prev) {
      throw InputError(fmt::format("workspace report: point {} is out of grid order (x fastest, "
                                   "then y, then z)",
                                   m));
    }
    if (flat == prev + 1 && idx[0] > 0) {
      rn.back() += 1.0;
    } else {
      ri.push_back(static_cast<double>(idx[0]));
      rj.push_back(static_cast<double>(idx[1]));
      rk.push_back(static_cast<double>(idx[2]));
      rn.push_back(1.0);
    }
    prev = flat;
  }
  json j;
  j["n"] = n;
  // The grid indices and run lengths are stored as float32, exact below 2^24: a grid with more
  // cubes along one axis (possible under compute_workspace's 2e9 in all only when the other axes
  // have few) is refused.
  for (int a = 0; a < 3; ++a) {
    if (w.cells[static_cast<std::size_t>(a)] > (std::int64_t{1} << 24)) {
      throw InputError(fmt::format("workspace report: {} cubes along {}: at most 2^24 can be "
                                   "shown; use a coarser resolution",
                                   w.cells[static_cast<std::size_t>(a)], "xyz"[a]));
    }
  }
  j["runs"] = {{"i", float32_column(ri)},
               {"j", float32_column(rj)},
               {"k", float32_column(rk)},
               {"n", float32_column(rn)}};
  const std::array<std::vector<std::size_t>, 3> orders{axis_order(grid, 0), axis_order(grid, 1),
                                                       axis_order(grid, 2)};
  const char* axis[3] = {"x", "y", "z"};
  std::vector<std::pair<std::string, std::vector<double>>> columns;
  columns.emplace_back("min_measure", p.min_measure);
  columns.emplace_back("min_limb", gather(n, [&](std::size_t m) { return double(p.min_limb[m] + 1); }));
  columns.emplace_back("mass_condition", p.mass_condition);
  for (int i = 0; i < 3; ++i) {
    columns.emplace_back(fmt::format("K_{}", axis[i]),
                         gather(n, [&](std::size_t m) { return p.holding_force[m][i]; }));
  }
  columns.emplace_back("force_capability", p.force_capability);
  json order = json::object();
  for (const auto& [name, values] : columns) {
    int a = 0;
    j[name] = shortest_column(values, orders, a);
    order[name] = axis[a];
  }
  j["order"] = std::move(order);
  return j;
}

json workspace_figures_json(const WorkspaceResult& w) {
  const bool any = w.usable_points > 0;
  const auto extreme = [&](const WorkspaceExtreme& e) {
    return any ? json{{"value", finite_or_null(e.value)}, {"q", vec_json(e.q)}} : json(nullptr);
  };
  json j;
  j["resolution"] = w.resolution;
  j["margin"] = w.margin;
  j["refine"] = w.refine;
  j["max_force"] = finite_or_null(w.max_force);
  j["box"] = {{"min", vec_json(w.box_min)}, {"max", vec_json(w.box_max)}, {"volume", w.box_volume}};
  j["cells"] = w.cells;
  j["grid_points"] = w.grid_points;
  j["usable_points"] = w.usable_points;
  j["inside_cells"] = w.inside_cells;
  j["boundary_cells"] = w.boundary_cells;
  j["boundary_leaves"] = w.boundary_leaves;
  j["volume"] = w.volume;
  j["volume_lower"] = w.volume_lower;
  j["volume_upper"] = w.volume_upper;
  j["volume_error_bound"] = w.volume_error_bound;
  j["usable_extent"] = any ? json{{"min", vec_json(w.usable_min)}, {"max", vec_json(w.usable_max)}}
                           : json(nullptr);
  j["min_measure"] = extreme(w.min_measure);
  j["max_mass_condition"] = extreme(w.max_mass_condition);
  j["max_holding_force"] = extreme(w.max_holding_force);
  j["min_force_capability"] = extreme(w.min_force_capability);
  return j;
}

json workspace_path_json(const WorkspacePathCheck& path) {
  json p;
  p["inside"] = path.inside;
  p["first_outside_time"] = path.inside ? json(nullptr) : json(path.first_outside_time);
  p["first_outside_point"] = path.inside ? json(nullptr) : vec_json(path.first_outside_point);
  p["min_singularity_measure"] = finite_or_null(path.min_singularity_measure);
  p["min_singularity_limb"] =
      path.min_singularity_limb >= 0 ? json(path.min_singularity_limb + 1) : json(nullptr);
  p["min_singularity_time"] = path.min_singularity_time;
  p["min_singularity_point"] = vec_json(path.min_singularity_point);
  const std::vector<Eigen::Vector3d>& s = path.samples;
  const char* axis[3] = {"x", "y", "z"};
  json samples;
  for (int i = 0; i < 3; ++i) {
    samples[axis[i]] = float32_column(gather(s.size(), [&](std::size_t k) { return s[k][i]; }));
  }
  p["samples"] = std::move(samples);
  return p;
}

}  // namespace

std::string render_report(const ReportInput& input, const fs::path& assets_dir) {
  check_report_assets(assets_dir);
  return render_page(input.title, report_data(input), assets_dir);
}

namespace {

// The keys a workspace page draws from: "robot_label", "model", "robot", "workspace", "points",
// "path" (workspace_report_data's, and the chosen member's of design_report_data).
json workspace_section_json(const std::string& robot_label, const Model* model,
                            const WorkspaceResult* workspace, const WorkspacePathCheck* path) {
  if (model == nullptr) throw InputError("workspace report: no model given");
  if (workspace == nullptr) throw InputError("workspace report: no workspace given");
  const WorkspaceResult& w = *workspace;
  if (w.cancelled) {
    throw InputError("workspace report: the workspace computation was cancelled; its figures are "
                     "partial");
  }
  if (static_cast<std::int64_t>(w.points.size()) != w.usable_points) {
    throw InputError(fmt::format("workspace report: the workspace has {} points for {} usable "
                                 "ones; compute it with WorkspaceOptions::keep_points",
                                 w.points.size(), w.usable_points));
  }
  json j;
  j["robot_label"] = robot_label;
  j["model"] = model_json(*model);
  j["robot"] = robot_json(model->params());
  j["workspace"] = workspace_figures_json(w);
  j["points"] = workspace_points_json(w);
  j["path"] = path != nullptr ? workspace_path_json(*path) : json(nullptr);
  return j;
}

}  // namespace

json workspace_report_data(const WorkspaceReportInput& input) {
  json j;
  j["schema"] = "cpmsim-workspace-report/1";
  j["title"] = input.title;
  j["description"] = input.description;
  j.update(workspace_section_json(input.robot_label, input.model, input.workspace, input.path));
  j["tool_version"] = version();
  j["command"] = input.command;
  return j;
}

std::string render_workspace_report(const WorkspaceReportInput& input, const fs::path& assets_dir) {
  check_report_assets(assets_dir);
  return render_page(input.title, workspace_report_data(input), assets_dir);
}

json design_report_data(const DesignReportInput& input) {
  if (input.scenario == nullptr || input.options == nullptr || input.result == nullptr) {
    throw InputError("design report: no scenario, options or result given");
  }
  if (input.result->cancelled) {
    throw InputError("design report: the search was cancelled; its front is not the search's");
  }
  const DesignOptions& o = *input.options;
  json design = design_document(*input.scenario, o, *input.result);
  design["warnings"] = input.warnings;
  json units = json::object();
  for (const DesignVariable& v : o.vary) units[v.key] = design_key_unit(v.key);
  for (DesignObjective d : o.objectives) units[design_objective_name(d)] = design_objective_unit(d);
  json chosen(nullptr);
  if (input.chosen) {
    const std::size_t k = *input.chosen;
    if (k >= input.result->front.size()) {
      throw InputError(fmt::format("design report: the chosen member {} is not on the front of {}",
                                   k, input.result->front.size()));
    }
    chosen = {{"member", k},
              {"label", fmt::format("front_{:03d}", k)},
              {"rule", input.chosen_rule},
              {"design", design["front"][k]["design"]},
              {"objectives", design["front"][k]["objectives"]},
              {"workspace", workspace_section_json("the plant's robot", input.chosen_model,
                                                   input.chosen_workspace, input.chosen_path)}};
  }
  json j;
  j["schema"] = "cpmsim-design-report/1";
  j["title"] = input.title;
  j["description"] = input.description;
  j["design"] = std::move(design);
  j["units"] = std::move(units);
  j["chosen"] = std::move(chosen);
  j["tool_version"] = version();
  j["command"] = input.command;
  return j;
}

std::string render_design_report(const DesignReportInput& input) {
  return render_page(input.title, design_report_data(input), fs::path());
}

}  // namespace cpmsim
