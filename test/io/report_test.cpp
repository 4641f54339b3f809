// The report writer: asset lookup and its errors, the page's escaping, and the embedded data
// against the kinematics and dynamics it is drawn from. The page itself is tested in a browser by
// report_browser_test.mjs.
#include "cpmsim/io/report.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/kinematics/kinematics.hpp"

namespace cpmsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("cpmsim_report_test_" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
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
    in.runs.push_back({"ct", controller, &result, std::nullopt});
    return in;
  }
};

TEST(ReportAssets, FirstMissingFileIsNamed) {
  TempDir dir;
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
  TempDir empty;
  EXPECT_THROW(render_report(run.input(), empty.path), InputError);
}

// End tags inside the inlined libraries, the title or the data cannot close their element (nor
// "<!--" put a script into its escaped state): only the page's five scripts and two style
// sheets end, there is one title, and the data parse back.
TEST(Report, EscapesEndTagsInAssetsTitleAndData) {
  TempDir assets;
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
  EXPECT_EQ(data["runs"][0]["trace"]["t"].size(), run.result.trace.size());
}

TEST(Report, DataHoldsTheTraceExactly) {
  ShortRun run;
  ASSERT_TRUE(run.result.status.ok());
  const Trace& tr = run.result.trace;
  const json j = report_data(run.input());
  const json& t = j["runs"][0]["trace"];
  ASSERT_EQ(t["t"].size(), tr.size());
  const char* axis[3] = {"x", "y", "z"};
  for (std::size_t k = 0; k < tr.size(); ++k) {
    EXPECT_EQ(t["t"][k].get<double>(), tr.t[k]);
    for (int i = 0; i < 3; ++i) {
      const std::string a = axis[i];
      EXPECT_EQ(t[a][k].get<double>(), tr.q[k][i]);
      EXPECT_EQ(t["e_" + a][k].get<double>(), tr.e[k][i]);
      EXPECT_EQ(t["edot_" + a][k].get<double>(), tr.edot[k][i]);
      EXPECT_EQ(t["F_" + a][k].get<double>(), tr.force[k][i]);
      EXPECT_EQ(t["th" + std::to_string(i + 1) + "1"][k].get<double>(), tr.angles[k].theta1[i]);
      EXPECT_EQ(t["th" + std::to_string(i + 1) + "2"][k].get<double>(), tr.angles[k].theta2[i]);
      EXPECT_EQ((t["sat"][k].get<int>() >> i) & 1, tr.saturated[k][i] ? 1 : 0);
    }
  }
  EXPECT_EQ(j["runs"][0]["metrics"]["samples"], tr.size());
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
  ASSERT_EQ(d["t"].size(), run.result.trace.size());
  KinematicsData kin;
  for (const std::size_t k : {std::size_t{0}, d["t"].size() - 1}) {
    const double t = d["t"][k];
    EXPECT_EQ(t, run.result.trace.t[k]);
    const Eigen::Vector3d qd = run.line.at(t).q;
    ASSERT_EQ(inverse_kinematics(run.model, qd, kin), KinematicsStatus::ok);
    const Eigen::Vector3d K = gravity_terms(run.model, kin);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(d[std::string("F_") + "xyz"[i]][k].get<double>(), K[i], 1e-9) << "t = " << t;
    }
  }
  const std::size_t mid = d["t"].size() / 3;
  const TrajectoryPoint p = run.line.at(d["t"][mid].get<double>());
  ASSERT_EQ(inverse_kinematics(run.model, p.q, kin), KinematicsStatus::ok);
  DynamicsTerms terms;
  dynamics_terms(run.model, kin, p.qd, terms);
  const Eigen::Vector3d F = terms.M * p.qdd + terms.Gqd + terms.K;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(d[std::string("F_") + "xyz"[i]][mid].get<double>(), F[i], 1e-9 * (1 + std::abs(F[i])));
  }
}

}  // namespace
}  // namespace cpmsim
