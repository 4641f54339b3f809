// The report writer: asset lookup and its errors, the page's escaping, and the embedded data
// against the kinematics and dynamics it is drawn from. The page itself is tested in a browser by
// report_browser_test.mjs.
#include "cpmsim/output/report.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/output/documents.hpp"
#include "cpmsim/study/design.hpp"
#include "cpmsim/study/paper.hpp"

namespace cpmsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct ReportDir {
  fs::path path;
  ReportDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("cpmsim_report_test_" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~ReportDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// An assets folder whose scripts hold `js` and style sheets `css`.
void fill_assets(const fs::path& dir, const std::string& js, const std::string& css = "") {
  for (const std::string& f : report_asset_files()) {
    write(dir / f, f.size() > 4 && f.substr(f.size() - 4) == ".css" ? css : js);
  }
}

// Occurrences of needle (lower case) in s, ignoring case.
std::size_t count(const std::string& s, const std::string& needle) {
  std::string lower = s;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::size_t n = 0;
  for (std::size_t i = lower.find(needle); i != std::string::npos; i = lower.find(needle, i + 1)) ++n;
  return n;
}

// ---- a decoder of the embedded columns, written from the format documented at report_data ----

std::vector<std::uint8_t> from_base64(const std::string& text) {
  const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  EXPECT_EQ(text.size() % 4, 0u);
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=') break;
    const std::size_t d = digits.find(c);
    EXPECT_NE(d, std::string::npos) << "not a base64 digit: " << c;
    acc = (acc << 6) | static_cast<std::uint32_t>(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xff));
    }
  }
  return out;
}

// The values of an embedded column, NaN where the page reads null.
std::vector<double> decode(const json& column) {
  const std::size_t n = column.at("n").get<std::size_t>();
  const std::vector<std::uint8_t> bytes = from_base64(column.at("base64").get<std::string>());
  std::vector<double> out;
  const std::string type = column.at("type");
  if (type == "float64") {
    EXPECT_EQ(bytes.size(), 8 * n);
    for (std::size_t k = 0; 8 * k + 8 <= bytes.size(); ++k) {
      std::uint64_t b = 0;
      for (int i = 7; i >= 0; --i) b = (b << 8) | bytes[8 * k + i];
      double v;
      std::memcpy(&v, &b, sizeof v);
      out.push_back(v);
    }
  } else if (type == "float32-delta2") {
    std::size_t pos = 0;
    std::int64_t key1 = 0, key2 = 0;
    for (std::size_t k = 0; k < n && pos < bytes.size(); ++k) {
      std::uint64_t z = 0;
      for (int shift = 0;; shift += 7) {
        const std::uint8_t b = bytes.at(pos++);
        z |= std::uint64_t(b & 0x7f) << shift;
        if (!(b & 0x80)) break;
      }
      const std::int64_t d2 = (z & 1) ? -std::int64_t(z >> 1) - 1 : std::int64_t(z >> 1);
      // key = d2 + 2 key[k-1] - key[k-2], taken modulo 2^32 into the int32 range.
      std::int64_t key = (d2 + 2 * key1 - key2) % (std::int64_t(1) << 32);
      if (key < -(std::int64_t(1) << 31)) key += std::int64_t(1) << 32;
      if (key >= (std::int64_t(1) << 31)) key -= std::int64_t(1) << 32;
      const std::uint32_t b =
          key >= 0 ? std::uint32_t(key) : (std::uint32_t(-1 - key) | 0x80000000u);
      float f;
      std::memcpy(&f, &b, sizeof f);
      out.push_back(f);
      key2 = key1;
      key1 = key;
    }
    EXPECT_EQ(pos, bytes.size()) << "bytes left over or missing";
  } else {
    ADD_FAILURE() << "unknown column type " << type;
  }
  EXPECT_EQ(out.size(), n);
  return out;
}

// The nearest float32 to v (v within the float32 range).
double f32(double v) { return static_cast<double>(static_cast<float>(v)); }

// Equal, or both NaN.
bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// A short computed-torque run on a rest-to-rest line, sampled at 100 Hz.
struct ShortRun {
  Model model;
  LineTrajectory line{{0.6, 0.425, 0.3}, {0.5, 0.5, 0.35}, 0.5};
  SimulationOptions options;
  ControllerParams controller;
  SimulationResult result;
  ShortRun() {
    options.sample_rate = 100.0;
    result = simulate(model, line, controller, options);
  }
  ReportInput input(const std::string& title = "test") const {
    ReportInput in;
    in.title = title;
    in.model = &model;
    in.trajectory = line;
    in.options = options;
    in.runs.push_back({"ct", controller, &result, std::nullopt, ActuatorParams{}, std::nullopt});
    return in;
  }
};

TEST(ReportAssets, FirstMissingFileIsNamed) {
  ReportDir dir;
  const auto message = [&] {
    try {
      check_report_assets(dir.path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string m = message();
  EXPECT_NE(m.find((dir.path / "three/build/three.min.js").string()), std::string::npos) << m;
  EXPECT_NE(m.find("npm ci"), std::string::npos) << m;
  write(dir.path / "three/build/three.min.js", "");
  m = message();
  EXPECT_NE(m.find("OrbitControls.js"), std::string::npos) << m;
  fill_assets(dir.path, "");
  EXPECT_NO_THROW(check_report_assets(dir.path));
}

TEST(ReportAssets, OptionBeforeEnvironmentBeforeDefault) {
  const char* saved = std::getenv("CPMSIM_REPORT_ASSETS");
  const std::string saved_value = saved ? saved : "";
  ::setenv("CPMSIM_REPORT_ASSETS", "/from/env", 1);
  EXPECT_EQ(report_assets_dir("/from/option"), fs::path("/from/option"));
  EXPECT_EQ(report_assets_dir(), fs::path("/from/env"));
  ::setenv("CPMSIM_REPORT_ASSETS", "", 1);
  const fs::path fallback = report_assets_dir();
  ::unsetenv("CPMSIM_REPORT_ASSETS");
  EXPECT_EQ(report_assets_dir(), fallback);
  EXPECT_EQ(fallback.filename(), "node_modules");  // web/node_modules of the source tree
  if (saved) ::setenv("CPMSIM_REPORT_ASSETS", saved_value.c_str(), 1);
}

TEST(Report, RejectsMissingInputs) {
  ShortRun run;
  ReportInput in = run.input();
  in.runs.clear();
  EXPECT_THROW(report_data(in), InputError);
  in = run.input();
  in.runs[0].result = nullptr;
  EXPECT_THROW(report_data(in), InputError);
  in = run.input();
  in.model = nullptr;
  EXPECT_THROW(report_data(in), InputError);
  ReportDir empty;
  EXPECT_THROW(render_report(run.input(), empty.path), InputError);
}

// End tags inside the inlined libraries, the title or the data cannot close their element (nor
// "<!--" put a script into its escaped state): only the page's five scripts and two style
// sheets end, there is one title, and the data parse back.
TEST(Report, EscapesEndTagsInAssetsTitleAndData) {
  ReportDir assets;
  fill_assets(assets.path, "var s = '</script><script>alert(1)</SCRIPT>'; // <!-- x",
              ".a { content: '</style><b>'; }");
  ShortRun run;
  const std::string title = "a </script> & <b>\"x\"</b>";
  ReportInput in = run.input(title);
  in.runs[0].label = "</script><!--";
  const std::string html = render_report(in, assets.path);
  EXPECT_EQ(count(html, "</script"), 5u);
  EXPECT_EQ(count(html, "</style"), 2u);
  EXPECT_EQ(count(html, "<!--"), 0u);
  EXPECT_EQ(count(html, "<title>"), 1u);
  EXPECT_EQ(count(html, "</title"), 1u);
  EXPECT_NE(html.find("<title>a &lt;/script&gt; &amp; &lt;b&gt;&quot;x&quot;&lt;/b&gt;</title>"),
            std::string::npos);
  const std::string open = "<script type=\"application/json\" id=\"cpmsim-data\">";
  const std::size_t begin = html.find(open) + open.size();
  const std::size_t end = html.find("</script>", begin);
  const json data = json::parse(html.substr(begin, end - begin));
  EXPECT_EQ(data["title"], title);
  EXPECT_EQ(data["runs"][0]["label"], "</script><!--");
  EXPECT_EQ(decode(data["runs"][0]["trace"]["t"]).size(), run.result.trace.size());
}

// Times exactly, every other column as the nearest float32 (the documented precision), the
// saturation flags as a bit mask.
TEST(Report, DataHoldsTheTraceAsDocumented) {
  ShortRun run;
  ASSERT_TRUE(run.result.status.ok());
  const Trace& tr = run.result.trace;
  const json j = report_data(run.input());
  EXPECT_EQ(j["schema"], "cpmsim-report/2");
  const json& t = j["runs"][0]["trace"];
  EXPECT_EQ(t["t"]["type"], "float64");
  const std::vector<double> times = decode(t["t"]);
  ASSERT_EQ(times.size(), tr.size());
  const char* axis[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const std::string a = axis[i];
    const std::string th1 = "th" + std::to_string(i + 1) + "1";
    const std::string th2 = "th" + std::to_string(i + 1) + "2";
    for (const std::string& c : {a, "e_" + a, "edot_" + a, "F_" + a, th1, th2}) {
      EXPECT_EQ(t[c]["type"], "float32-delta2") << c;
    }
    const std::vector<double> q = decode(t[a]), e = decode(t["e_" + a]),
                              edot = decode(t["edot_" + a]), F = decode(t["F_" + a]),
                              theta1 = decode(t[th1]), theta2 = decode(t[th2]);
    ASSERT_EQ(q.size(), tr.size());
    for (std::size_t k = 0; k < tr.size(); ++k) {
      EXPECT_EQ(q[k], f32(tr.q[k][i])) << a << " " << k;
      EXPECT_EQ(e[k], f32(tr.e[k][i])) << a << " " << k;
      EXPECT_EQ(edot[k], f32(tr.edot[k][i])) << a << " " << k;
      EXPECT_EQ(F[k], f32(tr.force[k][i])) << a << " " << k;
      EXPECT_EQ(theta1[k], f32(tr.angles[k].theta1[i])) << a << " " << k;
      EXPECT_EQ(theta2[k], f32(tr.angles[k].theta2[i])) << a << " " << k;
    }
  }
  const std::vector<double> sat = decode(t["sat"]);
  for (std::size_t k = 0; k < tr.size(); ++k) {
    EXPECT_EQ(times[k], tr.t[k]);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ((static_cast<int>(sat[k]) >> i) & 1, tr.saturated[k][i] ? 1 : 0) << k;
    }
  }
  EXPECT_EQ(j["runs"][0]["metrics"]["samples"], tr.size());
}

// Values the coding must carry through its integer keys: both zeros, signs changing, jumps
// across the whole float32 range, the smallest subnormal, the largest float32; NaN for what
// float32 cannot hold.
// The sliders' friction is in the data only for a plant with friction, column by column.
TEST(Report, FrictionColumnsOnlyWithFriction) {
  ShortRun run;
  EXPECT_FALSE(report_data(run.input())["runs"][0]["trace"].contains("F_fric_x"));
  Trace& tr = run.result.trace;
  for (std::size_t k = 0; k < tr.size(); ++k) tr.friction[k] = Eigen::Vector3d(0.5 * k, -1.0, 3.25);
  const json t = report_data(run.input())["runs"][0]["trace"];
  const std::vector<double> fx = decode(t["F_fric_x"]), fy = decode(t["F_fric_y"]),
                            fz = decode(t["F_fric_z"]);
  for (std::size_t k = 0; k < tr.size(); ++k) {
    EXPECT_EQ(fx[k], f32(0.5 * k));
    EXPECT_EQ(fy[k], -1.0);
    EXPECT_EQ(fz[k], 3.25);
  }
}

// A law's state (the adaptive law's estimates) is embedded as columns named after it, and the
// plant's true values, given, keyed by the same names (the base parameters' order).
TEST(Report, StateColumnsAndTrueValues) {
  ShortRun run;
  EXPECT_FALSE(report_data(run.input())["runs"][0].contains("state_names"));
  Trace& tr = run.result.trace;
  tr.state_names = {"A_hat", "B_hat", "C_hat", "E_hat", "fv_x_hat", "fv_y_hat", "fv_z_hat",
                    "FC_x_hat", "FC_y_hat", "FC_z_hat"};
  tr.state.clear();
  for (std::size_t k = 0; k < tr.size(); ++k) {
    for (std::size_t i = 0; i < tr.state_names.size(); ++i) tr.state.push_back(0.25 * k + i);
  }
  ReportInput in = run.input();
  BaseParameters truth;
  for (int j = 0; j < kNumBaseParameters; ++j) truth[j] = 10.0 + j;
  in.runs[0].true_parameters = truth;
  const json r = report_data(in)["runs"][0];
  ASSERT_EQ(r["state_names"].size(), 10u);
  for (std::size_t i = 0; i < tr.state_names.size(); ++i) {
    const std::vector<double> v = decode(r["trace"][tr.state_names[i]]);
    ASSERT_EQ(v.size(), tr.size());
    for (std::size_t k = 0; k < tr.size(); ++k) EXPECT_EQ(v[k], f32(0.25 * k + i));
    EXPECT_EQ(r["true_state"][tr.state_names[i]].get<double>(), 10.0 + static_cast<double>(i));
  }
  // Without true values, no true_state.
  EXPECT_FALSE(report_data(run.input())["runs"][0].contains("true_state"));
}

TEST(Report, ColumnsKeepSpecialValues) {
  ShortRun run;
  Trace& tr = run.result.trace;
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double fmax = std::numeric_limits<float>::max();
  const double fsub = std::numeric_limits<float>::denorm_min();
  const std::vector<double> values{0.0,  -0.0,  1.0,   -1.0, fsub, -fsub, fmax, -fmax, 1e-30,
                                   -1e30, 0.1,   nan,   inf,  -inf, 1e39,  -1e39, 2.5,  -0.0};
  ASSERT_GE(tr.size(), values.size());
  for (std::size_t k = 0; k < values.size(); ++k) tr.force[k].x() = values[k];
  const std::vector<double> F = decode(report_data(run.input())["runs"][0]["trace"]["F_x"]);
  for (std::size_t k = 0; k < values.size(); ++k) {
    const double v = values[k];
    const bool representable = std::isfinite(v) && std::abs(v) <= fmax;
    const double want = representable ? f32(v) : nan;
    EXPECT_TRUE(same(F[k], want)) << "sample " << k << ": " << v << " read as " << F[k];
    if (want == 0.0) {
      EXPECT_EQ(std::signbit(F[k]), std::signbit(v)) << "sample " << k;
    }
  }
  for (std::size_t k = values.size(); k < tr.size(); ++k) EXPECT_EQ(F[k], f32(tr.force[k].x()));
}

// The paper's four runs (4001 samples each) and the desired motion embed in under 1 MB, about
// 3 bytes per value at most, so that with the 0.7 MB of inlined libraries and the page's script
// the table3 report stays below 2 MB (the browser test bounds the whole file). As JSON numbers they took 6.5 MB.
TEST(Report, PaperRunsEmbedCompactly) {
  const std::vector<Table3Result> rows = run_table3();
  const Scenario sc = paper_scenario();
  const Model model(sc.robot);
  ReportInput in;
  in.title = "table3";
  in.model = &model;
  in.trajectory = sc.trajectory;
  in.options = SimulationOptions{};
  for (const Table3Result& r : rows) {
    in.runs.push_back({controller_name(r.paper.type), paper_scenario(r.paper.type).controller,
                       &r.result, r.paper, ActuatorParams{}, std::nullopt});
  }
  ReportDir assets;
  fill_assets(assets.path, "");
  const std::string html = render_report(in, assets.path);
  std::size_t values = 0;
  for (const Table3Result& r : rows) values += 19 * r.result.trace.size();  // t + 18 columns
  values += 7 * rows.front().result.trace.size();  // the desired t, q_d and F_d
  EXPECT_GT(values, 300000u);
  // The data alone: the page's own script (which also builds the workspace report) comes on top.
  const std::size_t data = report_data(in).dump().size();
  EXPECT_LT(data, 3 * values) << data << " bytes of data for " << values << " values";
  EXPECT_LT(html.size(), data + 250000u) << "the page around the data: " << html.size() - data;
}

// The page draws limb i with A_i = slider_origin + slider_axis (slider_axis . q),
// M_i = A_i + L1 (cos th_i1 u + sin th_i1 v), B_i = M_i + L2 (cos th_i2 u + sin th_i2 v): with the
// embedded geometry these are joint_positions of the inverse kinematics, and B_i sits on the
// platform, on all 8 postures.
TEST(Report, EmbeddedGeometryGivesTheJointPositions) {
  const Eigen::Vector3d q(0.52, 0.46, 0.33);
  for (int index = 0; index < 8; ++index) {
    RobotParams p;
    p.posture = posture_from_index(index);
    const Model model(p);
    KinematicsData kin;
    ASSERT_EQ(inverse_kinematics(model, q, kin), KinematicsStatus::ok);
    const JointPositions want = joint_positions(model, q, kin);
    const PassiveAngles a = passive_angles(kin);
    ShortRun run;
    ReportInput in = run.input();
    in.model = &model;
    const json g = report_data(in)["model"];
    const auto v3 = [](const json& x) { return Eigen::Vector3d(x[0], x[1], x[2]); };
    for (int i = 0; i < 3; ++i) {
      const json& limb = g["limbs"][i];
      const Eigen::Vector3d axis = v3(limb["slider_axis"]);
      const Eigen::Vector3d u = v3(limb["u_axis"]);
      const Eigen::Vector3d v = v3(limb["v_axis"]);
      const Eigen::Vector3d A = v3(limb["slider_origin"]) + axis * axis.dot(q);
      const Eigen::Vector3d M =
          A + model.L1() * (std::cos(a.theta1[i]) * u + std::sin(a.theta1[i]) * v);
      const Eigen::Vector3d B =
          M + model.L2() * (std::cos(a.theta2[i]) * u + std::sin(a.theta2[i]) * v);
      EXPECT_LT((A - want.A.col(i)).norm(), 1e-12) << "posture " << index << " limb " << i;
      EXPECT_LT((M - want.M.col(i)).norm(), 1e-12) << "posture " << index << " limb " << i;
      EXPECT_LT((B - want.B.col(i)).norm(), 1e-12) << "posture " << index << " limb " << i;
      // B_i on the platform's face: |B_i - q| = L.
      EXPECT_NEAR((B - q).norm(), model.L(), 1e-12);
    }
  }
}

// Desired forces: at the line's rest ends only gravity needs balancing (K, eq. 39), and
// between them F_d = M q_d_ddot + G q_d_dot + K from the dynamics terms.
TEST(Report, DesiredForcesFromInverseDynamics) {
  ShortRun run;
  const json d = report_data(run.input())["desired"];
  const std::vector<double> t = decode(d["t"]);
  ASSERT_EQ(t.size(), run.result.trace.size());
  std::vector<double> F[3];
  for (int i = 0; i < 3; ++i) F[i] = decode(d[std::string("F_") + "xyz"[i]]);
  // Tolerance: 1e-9 relative for the dynamics, plus the float32 rounding, at most 2^-24 |F|.
  const auto tol = [](double f) { return 1e-9 * (1 + std::abs(f)) + std::ldexp(std::abs(f), -24); };
  KinematicsData kin;
  for (const std::size_t k : {std::size_t{0}, t.size() - 1}) {
    EXPECT_EQ(t[k], run.result.trace.t[k]);
    const Eigen::Vector3d qd = run.line.at(t[k]).q;
    ASSERT_EQ(inverse_kinematics(run.model, qd, kin), KinematicsStatus::ok);
    const Eigen::Vector3d K = gravity_terms(run.model, kin);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(F[i][k], K[i], tol(K[i])) << "t = " << t[k];
  }
  const std::size_t mid = t.size() / 3;
  const TrajectoryPoint p = run.line.at(t[mid]);
  ASSERT_EQ(inverse_kinematics(run.model, p.q, kin), KinematicsStatus::ok);
  DynamicsTerms terms;
  dynamics_terms(run.model, kin, p.qd, terms);
  const Eigen::Vector3d Fd = terms.M * p.qdd + terms.Gqd + terms.K;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(F[i][mid], Fd[i], tol(Fd[i]));
}

// The report's run colours (web/report/report.js, RUN_COLORS): twelve, pairwise at least 60
// apart in RGB, so that compare's ten laws (and up to twelve runs) each get their own.
TEST(Report, TwelveDistinctRunColours) {
  std::ifstream in(std::string(CPMSIM_SOURCE_DIR) + "/web/report/report.js");
  ASSERT_TRUE(in) << "web/report/report.js";
  const std::string js((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t begin = js.find("RUN_COLORS = [");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = js.find(']', begin);
  std::vector<std::array<int, 3>> colours;
  for (std::size_t k = js.find('#', begin); k < end; k = js.find('#', k + 1)) {
    std::array<int, 3> rgb{};
    for (int c = 0; c < 3; ++c) rgb[c] = std::stoi(js.substr(k + 1 + 2 * c, 2), nullptr, 16);
    colours.push_back(rgb);
  }
  ASSERT_GE(colours.size(), 12u);
  for (std::size_t a = 0; a < colours.size(); ++a) {
    for (std::size_t b = a + 1; b < colours.size(); ++b) {
      double d2 = 0.0;
      for (int c = 0; c < 3; ++c) d2 += std::pow(colours[a][c] - colours[b][c], 2);
      EXPECT_GE(std::sqrt(d2), 60.0) << "colours " << a << " and " << b;
    }
  }
}


// ---- the workspace report ---------------------------------------------------------------------

// The paper's robot (RobotParams' defaults) on a coarse grid, with its points.
WorkspaceResult coarse_workspace(double resolution = 0.1) {
  WorkspaceOptions o;
  o.resolution = resolution;
  o.margin = 0.05;
  o.refine = 1;
  return compute_workspace(RobotParams{}, 120.0, o);
}

TEST(WorkspaceReport, RejectsMissingCancelledPointlessAndOffGridInputs) {
  const Model model{RobotParams{}};
  const WorkspaceResult w = coarse_workspace();
  ASSERT_GT(w.points.size(), 100u);
  WorkspaceReportInput in;
  in.model = &model;
  in.workspace = &w;
  EXPECT_NO_THROW(workspace_report_data(in));
  const auto message = [&](const WorkspaceReportInput& bad) {
    try {
      workspace_report_data(bad);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  WorkspaceReportInput no_model = in;
  no_model.model = nullptr;
  EXPECT_NE(message(no_model).find("no model"), std::string::npos);
  WorkspaceReportInput no_workspace = in;
  no_workspace.workspace = nullptr;
  EXPECT_NE(message(no_workspace).find("no workspace"), std::string::npos);
  WorkspaceResult cancelled = w;
  cancelled.cancelled = true;
  in.workspace = &cancelled;
  EXPECT_NE(message(in).find("cancelled"), std::string::npos);
  WorkspaceResult pointless = w;
  pointless.points = WorkspacePoints{};
  in.workspace = &pointless;
  EXPECT_NE(message(in).find("keep_points"), std::string::npos) << message(in);
  WorkspaceResult off_grid = w;
  off_grid.points.q[7].y() += 1e-9;
  in.workspace = &off_grid;
  EXPECT_NE(message(in).find("point 7"), std::string::npos) << message(in);
  WorkspaceResult swapped = w;
  std::swap(swapped.points.q[3], swapped.points.q[4]);
  in.workspace = &swapped;
  EXPECT_NE(message(in).find("out of grid order"), std::string::npos) << message(in);
  ReportDir empty;
  in.workspace = &w;
  EXPECT_THROW(render_workspace_report(in, empty.path), InputError);
}

// The points rebuilt as the page does (the runs' grid indices, each column put back from the
// order it is stored in) are compute_workspace's: the positions exactly, the measures to float32.
TEST(WorkspaceReport, PointsDecodeToTheWorkspacesPoints) {
  const Model model{RobotParams{}};
  const WorkspaceResult w = coarse_workspace();
  WorkspacePathCheck path;
  path.samples = {Eigen::Vector3d(0.25, 0.425, 0.3), Eigen::Vector3d(0.3, 0.4, 0.3)};
  WorkspaceReportInput in;
  in.model = &model;
  in.workspace = &w;
  in.path = &path;
  const json d = workspace_report_data(in);
  EXPECT_EQ(d["schema"], "cpmsim-workspace-report/1");
  const json& P = d["points"];
  const std::size_t n = w.points.size();
  ASSERT_EQ(P["n"].get<std::size_t>(), n);
  const std::vector<double> ri = decode(P["runs"]["i"]), rj = decode(P["runs"]["j"]),
                            rk = decode(P["runs"]["k"]), rn = decode(P["runs"]["n"]);
  std::vector<std::array<std::int64_t, 3>> grid;
  const double h = w.resolution;
  for (std::size_t r = 0; r < rn.size(); ++r) {
    for (std::int64_t t = 0; t < std::int64_t(rn[r]); ++t) {
      grid.push_back({std::int64_t(ri[r]) + t, std::int64_t(rj[r]), std::int64_t(rk[r])});
    }
  }
  ASSERT_EQ(grid.size(), n);
  for (std::size_t m = 0; m < n; ++m) {
    for (int a = 0; a < 3; ++a) {
      ASSERT_EQ(w.box_min[a] + h * double(grid[m][a]) + 0.5 * h, w.points.q[m][a]) << m << " " << a;
    }
  }
  std::vector<std::pair<std::string, std::vector<double>>> columns{
      {"min_measure", w.points.min_measure},
      {"mass_condition", w.points.mass_condition},
      {"force_capability", w.points.force_capability},
      {"K_x", {}}, {"K_y", {}}, {"K_z", {}}, {"min_limb", {}}};
  for (std::size_t m = 0; m < n; ++m) {
    for (int i = 0; i < 3; ++i) columns[3 + i].second.push_back(w.points.holding_force[m][i]);
    columns[6].second.push_back(w.points.min_limb[m] + 1);  // 1-based, as the CSV's
  }
  for (const auto& [name, want] : columns) {
    const std::string axis = P["order"][name];
    ASSERT_TRUE(axis == "x" || axis == "y" || axis == "z") << name << ": " << axis;
    const int a = axis[0] - 'x', b = (a + 1) % 3, c = (a + 2) % 3;
    // The m-th stored value belongs to the m-th point with axis a fastest, then b, then c.
    std::vector<std::size_t> order(n);
    for (std::size_t m = 0; m < n; ++m) order[m] = m;
    std::sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
      return std::make_tuple(grid[p][c], grid[p][b], grid[p][a]) <
             std::make_tuple(grid[q][c], grid[q][b], grid[q][a]);
    });
    const std::vector<double> stored = decode(P[name]);
    ASSERT_EQ(stored.size(), n) << name;
    for (std::size_t m = 0; m < n; ++m) {
      const double v = want[order[m]];
      const double expect = std::isfinite(v) ? double(float(v)) : std::nan("");
      if (std::isnan(expect)) {
        EXPECT_TRUE(std::isnan(stored[m])) << name << " " << m;
      } else {
        EXPECT_EQ(stored[m], expect) << name << " " << m;
      }
    }
  }
  EXPECT_EQ(decode(d["path"]["samples"]["x"]).size(), 2u);
  EXPECT_EQ(d["workspace"]["usable_points"].get<std::int64_t>(), std::int64_t(n));
}

// At the default resolution (0.02 m, about 210 000 points) the data stay a few MB: the page of
// workspace --report adds 0.7 MB of libraries.
TEST(WorkspaceReport, PaperRobotAtTheDefaultResolutionEmbedsCompactly) {
  const Model model{RobotParams{}};
  WorkspaceOptions o;
  o.margin = 0.01;
  o.refine = 0;
  const WorkspaceResult w = compute_workspace(RobotParams{}, 120.0, o);
  ASSERT_GT(w.points.size(), 200000u);
  WorkspaceReportInput in;
  in.model = &model;
  in.workspace = &w;
  const std::size_t bytes = workspace_report_data(in).dump().size();
  EXPECT_LT(bytes, 4.5e6) << bytes << " bytes for " << w.points.size() << " points";
}

// The design report embeds the document of design --json as it is (the members' designs and
// scores, null for a NaN), the units of its keys and objectives, and no library: its only
// scripts are the data and the page's own.
TEST(DesignReport, EmbedsTheDocumentWithUnitsAndNoLibrary) {
  Scenario sc;
  DesignOptions o;
  o.vary = {{"robot.L1", 0.4, 0.6}, {"robot.m1", 1.0, 3.0}};
  o.objectives = {DesignObjective::workspace_volume, DesignObjective::peak_force,
                  DesignObjective::mass_condition};
  o.population = 8;
  o.generations = 3;
  DesignResult r;
  r.front.push_back({{0.55, 1.25}, true, 0.0, {1.5, 38.25, 12.5}});
  r.front.push_back({{0.45, 2.75}, true, 0.0, {1.25, 37.5, 11.0}});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.baseline = {{0.5, 1.892994}, false, 0.125, {nan, nan, nan}};
  r.generations = 3;
  r.evaluations = 33;
  r.margin = 0.01;
  DesignReportInput in;
  in.title = "design </script> <b>";
  in.scenario = &sc;
  in.options = &o;
  in.result = &r;
  in.warnings = {"a warning"};
  const std::string html = render_design_report(in);
  EXPECT_EQ(count(html, "<script"), 2u);  // the data and the page's script
  EXPECT_EQ(count(html, "</script"), 2u);
  const std::string open = "<script type=\"application/json\" id=\"cpmsim-data\">";
  const std::size_t begin = html.find(open) + open.size();
  const json data = json::parse(html.substr(begin, html.find("</script>", begin) - begin));
  EXPECT_EQ(data["schema"], "cpmsim-design-report/1");
  EXPECT_EQ(data["title"], in.title);
  json document = design_document(sc, o, r);
  document["warnings"] = in.warnings;
  EXPECT_EQ(data["design"], document);
  const json& front = data["design"]["front"];
  ASSERT_EQ(front.size(), 2u);
  EXPECT_EQ(front[1]["design"]["robot.m1"].get<double>(), 2.75);
  EXPECT_EQ(front[0]["objectives"]["peak_force"].get<double>(), 38.25);
  EXPECT_TRUE(data["design"]["baseline"]["objectives"]["workspace_volume"].is_null());
  EXPECT_FALSE(data["design"]["baseline"]["feasible"].get<bool>());
  EXPECT_EQ(data["units"], (json{{"robot.L1", "m"}, {"robot.m1", "kg"}, {"workspace_volume", "m^3"},
                                 {"peak_force", "N"}, {"mass_condition", ""}}));
  EXPECT_TRUE(data["chosen"].is_null());
  r.cancelled = true;
  EXPECT_THROW(design_report_data(in), InputError);
  in.result = nullptr;
  EXPECT_THROW(design_report_data(in), InputError);
}

// The chosen member's section holds that member's design and objectives and, under "workspace",
// the very data a workspace report embeds for the same robot, workspace and path; a member off
// the front, or one without its workspace, is refused.
TEST(DesignReport, ChosenMemberCarriesTheWorkspaceReportsData) {
  Scenario sc;
  DesignOptions o;
  o.vary = {{"robot.L1", 0.4, 0.6}};
  o.objectives = {DesignObjective::workspace_volume, DesignObjective::peak_force};
  DesignResult r;
  r.front.push_back({{0.55}, true, 0.0, {1.5, 38.25}});
  r.front.push_back({{0.45}, true, 0.0, {1.25, 37.5}});
  r.baseline = {{0.5}, true, 0.0, {1.4, 39.0}};
  const Model model{RobotParams{}};
  const WorkspaceResult w = coarse_workspace();
  WorkspacePathCheck path;
  path.inside = true;
  path.samples = {Eigen::Vector3d(0.6, 0.425, 0.3), Eigen::Vector3d(0.425, 0.6, 0.3)};
  DesignReportInput in;
  in.scenario = &sc;
  in.options = &o;
  in.result = &r;
  in.chosen = 1;
  in.chosen_rule = "--choose 1";
  in.chosen_model = &model;
  in.chosen_workspace = &w;
  in.chosen_path = &path;
  const json c = design_report_data(in)["chosen"];
  EXPECT_EQ(c["member"], 1);
  EXPECT_EQ(c["label"], "front_001");
  EXPECT_EQ(c["rule"], "--choose 1");
  EXPECT_EQ(c["design"], (json{{"robot.L1", 0.45}}));
  EXPECT_EQ(c["objectives"], (json{{"workspace_volume", 1.25}, {"peak_force", 37.5}}));
  WorkspaceReportInput wi;
  wi.robot_label = "the plant's robot";
  wi.model = &model;
  wi.workspace = &w;
  wi.path = &path;
  json expected = workspace_report_data(wi);
  for (const char* k : {"schema", "title", "description", "tool_version", "command"}) expected.erase(k);
  EXPECT_EQ(c["workspace"], expected);
  DesignReportInput off = in;
  off.chosen = 2;
  EXPECT_THROW(design_report_data(off), InputError);
  DesignReportInput bare = in;
  bare.chosen_workspace = nullptr;
  EXPECT_THROW(design_report_data(bare), InputError);
}

}  // namespace
}  // namespace cpmsim
