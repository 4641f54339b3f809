#include "cpmsim/io/scenario_keys.hpp"

#include <algorithm>
#include <string>

namespace cpmsim {

namespace {

constexpr std::string_view kPaperLaws = "pd pd_gravity pd_feedforward computed_torque anfis_pd";
constexpr std::string_view kPerSlider = "number or [x, y, z]";

std::vector<ScenarioKey> make_keys() {
  // Within a table, the rows are in the order the reader lists them in its messages; a key of
  // several variants with different defaults has a row per variant.
  const std::string_view laws = kPaperLaws;
  return {
      // The tables.
      {"robot", "", "table", "", "the paper's robot", false, "",
       "the controller's model: the robot the laws are designed on (Tables 1-2)"},
      {"actuators", "", "table", "", "", false, "", "the actuators' limits"},
      {"trajectory", "", "table", "", "the paper's circle", false, "", "the desired motion q_d(t)"},
      {"controller", "", "table", "", "computed_torque, Table 3's gains", false, "", "the control law"},
      {"simulation", "", "table", "", "", false, "", "the integrator, the sampling and the run"},
      {"plant", "", "table", "", "[robot]'s robot, no friction", false, "",
       "the robot simulated (the real one), when it differs from [robot]"},
      {"sensors", "", "table", "", "exact", false, "",
       "what a sampled controller (simulation.control_rate > 0) measures"},
      {"uncertainty", "", "table", "", "none", false, "",
       "distributions of keys, drawn per run by montecarlo, sweep --runs, compare --runs and size --runs"},

      // [robot]
      {"robot.L", "", "number", "m", "0.105", true, "> 0", "half side of the moving platform"},
      {"robot.L1", "", "number", "m", "0.5", true, "> 0", "length of link 1 of each limb"},
      {"robot.L2", "", "number", "m", "0.373", true, "> 0", "length of link 2 of each limb"},
      {"robot.D", "", "number", "m", "0.9144", true, "> 0", "offset of limb 3's guide along y"},
      {"robot.m1", "", "number", "kg", "1.892994", true, "> 0", "link 1 of each limb, a uniform rod"},
      {"robot.m2", "", "number", "kg", "0.695528", true, "> 0",
       "link 2 of each limb, lumped half at M_i and half at B_i"},
      {"robot.m3", "", "number", "kg", "0.2", true, "> 0", "each slider"},
      {"robot.m4", "", "number", "kg", "0.3", true, "> 0", "the tool, on the moving platform"},
      {"robot.A", "", "number", "kg", "from the masses", false, "> 0; not with m1-m4",
       "base parameter: M = 2A I + 2B Gamma^T Gamma (identify writes it)"},
      {"robot.B", "", "number", "kg m^2", "from the masses", false, "> 0; not with m1-m4",
       "base parameter: rotational inertia of the links 1 about the sliders"},
      {"robot.C", "", "number", "N m", "from the masses", false, "finite; not with m1-m4",
       "base parameter: gravity moment of the links 1, K = -E g_hat + C Gamma^T w(q)"},
      {"robot.E", "", "number", "N", "from the masses", false, "finite; not with m1-m4",
       "base parameter: the weight the sliders carry"},
      {"robot.g", "", "number", "m/s^2", "9.81", true, "finite; not with gravity",
       "gravity's magnitude along +z, as in the paper"},
      {"robot.gravity", "", "[x, y, z]", "m/s^2", "[0.0, 0.0, 9.81]", true, "finite; not with g",
       "the gravity vector in the base frame"},
      {"robot.posture", "", "[s1, s2, s3]", "", "[1, -1, -1]", true, "each +1 or -1",
       "the elbow sign of limbs 1-3 (8 postures)"},
      {"robot.viscous", "", kPerSlider, "N s/m", "0.0", true, ">= 0",
       "the model's viscous slider friction f_v (friction compensation, adaptive estimates)"},
      {"robot.coulomb", "", kPerSlider, "N", "0.0", true, ">= 0",
       "the model's Coulomb slider friction F_C (friction compensation, adaptive estimates)"},
      {"robot.stroke", "", "[min, max] or [[min, max] x 3]", "m", "unbounded", false,
       "finite, min < max",
       "each slider's travel d_i = q_i (x, y, z; one pair: all three): trajectories, excite and "
       "cpmsim workspace keep within it (the built machine's: [plant] has none of its own)"},
      {"robot.design_margin", "", "number", "", "simulation.singularity_margin", false, "[0, 1)",
       "the least |sin(th_i1 - th_i2)| of the usable workspace (cpmsim workspace)"},

      // [actuators]
      {"actuators.max_force", "", "number", "N", "120.0", true, "> 0 (inf: no limit)",
       "each actuator's force limit: the commands saturate there"},
      {"actuators.max_speed", "", kPerSlider, "m/s", "none", false, "> 0",
       "the sliders' speed limit that retime keeps to (not simulated)"},

      // [plant]
      {"plant.type", "", "string", "", "\"model\"", true, "\"model\" or \"mujoco\"",
       "the engine: the Lagrangian model by RK4, or MuJoCo's closed chain (--plant overrides)"},
      {"plant.link2", "", "string", "", "\"lumped\"", true, "\"lumped\" or \"rod\"",
       "MuJoCo's link 2: the paper's lumped halves, or a uniform rod (--link2 overrides)"},
      {"plant.L", "", "number", "m", "[robot]'s", false, "> 0", "the real robot's platform half side"},
      {"plant.L1", "", "number", "m", "[robot]'s", false, "> 0", "the real robot's link 1"},
      {"plant.L2", "", "number", "m", "[robot]'s", false, "> 0", "the real robot's link 2"},
      {"plant.D", "", "number", "m", "[robot]'s", false, "> 0", "the real robot's guide offset"},
      {"plant.m1", "", "number", "kg", "[robot]'s", false, "> 0", "the real robot's link 1 mass"},
      {"plant.m2", "", "number", "kg", "[robot]'s", false, "> 0", "the real robot's link 2 mass"},
      {"plant.m3", "", "number", "kg", "[robot]'s", false, "> 0", "the real robot's slider mass"},
      {"plant.m4", "", "number", "kg", "[robot]'s", false, "> 0",
       "the real robot's tool (a heavier one than the controller knows)"},
      {"plant.A", "", "number", "kg", "[robot]'s", false, "> 0; not with m1-m4",
       "the real robot's base parameter A"},
      {"plant.B", "", "number", "kg m^2", "[robot]'s", false, "> 0; not with m1-m4",
       "the real robot's base parameter B"},
      {"plant.C", "", "number", "N m", "[robot]'s", false, "finite; not with m1-m4",
       "the real robot's base parameter C"},
      {"plant.E", "", "number", "N", "[robot]'s", false, "finite; not with m1-m4",
       "the real robot's base parameter E"},
      {"plant.g", "", "number", "m/s^2", "[robot]'s", false, "finite; not with gravity",
       "the real robot's gravity along +z"},
      {"plant.gravity", "", "[x, y, z]", "m/s^2", "[robot]'s", false, "finite; not with g",
       "the real robot's gravity vector"},
      {"plant.friction", "", "table", "", "no friction", false, "", "the sliders' friction"},
      {"plant.actuators", "", "table", "", "ideal", false, "",
       "the actuators' dynamics between the saturated command and the sliders"},

      // [plant.friction]
      {"plant.friction.model", "", "string", "", "\"stribeck\"", true, "\"stribeck\" or \"lugre\"",
       "static Stribeck + Coulomb + viscous curve, or LuGre with a bristle state"},
      {"plant.friction.coulomb", "", kPerSlider, "N", "0.0", true, ">= 0", "the Coulomb level F_C"},
      {"plant.friction.breakaway", "", kPerSlider, "N", "coulomb", false, ">= coulomb",
       "the Stribeck peak F_brk at breakaway_velocity (equal to coulomb: no peak)"},
      {"plant.friction.viscous", "", kPerSlider, "N s/m", "0.0", true, ">= 0", "the viscous coefficient f_v"},
      {"plant.friction.breakaway_velocity", "", kPerSlider, "m/s", "0.01", true, "> 0",
       "v_brk, where the Stribeck curve peaks"},
      {"plant.friction.bristle_stiffness", "lugre", kPerSlider, "N/m", "100000.0", true, "> 0",
       "LuGre's sigma0"},
      {"plant.friction.bristle_damping", "lugre", kPerSlider, "N s/m", "316.22776601683796", true,
       ">= 0", "LuGre's sigma1"},

      // [plant.actuators]
      {"plant.actuators.time_constant", "", "number", "s", "0.0", true, ">= 0",
       "first-order lag of each actuator (0: none)"},
      {"plant.actuators.delay", "", "number", "s", "0.0", true, ">= 0, a whole number of steps dt",
       "transport delay of each actuator (0: none)"},

      // [trajectory]: the keys of each type.
      {"trajectory.type", "", "string", "", "\"circle\"", true,
       "\"circle\", \"line\", \"waypoints\", \"spline\", \"fourier\" or \"retimed\"",
       "the kind of motion; its keys below"},
      {"trajectory.center", "circle", "[x, y, z]", "m", "[0.425, 0.425, 0.3]", true, "finite",
       "the circle's centre, in a plane z = const"},
      {"trajectory.radius", "circle", "number", "m", "0.175", true, "> 0", "the circle's radius"},
      {"trajectory.omega", "circle", "number", "rad/s", "1.5707963267948966", true, "finite",
       "the angular speed (pi/2: a turn in 4 s)"},
      {"trajectory.phase", "circle", "number", "rad", "0.0", true, "finite", "the angle at t = 0"},
      {"trajectory.duration", "circle", "number", "s", "4.0", true, "> 0", "the motion's length"},
      {"trajectory.start", "line", "[x, y, z]", "m", "required", false, "finite",
       "the line's first point (quintic rest-to-rest timing)"},
      {"trajectory.end", "line", "[x, y, z]", "m", "required", false, "finite", "the line's last point"},
      {"trajectory.duration", "line", "number", "s", "required", false, "> 0", "the move's length"},
      {"trajectory.points", "waypoints spline", "[[x, y, z], ...]", "m", "required", false,
       "at least 2 points",
       "waypoints: stopped at each point; spline: through them without stopping (quintic)"},
      {"trajectory.segment_duration", "waypoints spline", "number", "s", "required (or durations)",
       false, "> 0; not with durations", "the length of every segment"},
      {"trajectory.durations", "waypoints spline", "array of numbers", "s",
       "required (or segment_duration)", false, "> 0, one per segment", "each segment's length"},
      {"trajectory.center", "fourier", "[x, y, z]", "m", "[0.47, 0.41, 0.35]", true, "finite",
       "the mean position of the Fourier motion"},
      {"trajectory.base_frequency", "fourier", "number", "Hz", "0.2", true, "> 0",
       "f: the harmonics are l f; duration = periods / f"},
      {"trajectory.periods", "fourier", "integer", "", "1", true, "1 to 1000000", "whole periods run"},
      {"trajectory.a", "fourier", "3 arrays of numbers", "m/s",
       "[[0.08, -0.08], [0.07, -0.07], [0.05, -0.05]] (0 when only b is given)", false,
       "1 to 20 coefficients per axis; at rest at t = 0",
       "sine coefficients: q_i' = sum_l a_il cos(w l t) + b_il sin(w l t) (cpmsim excite writes them)"},
      {"trajectory.b", "fourier", "3 arrays of numbers", "m/s",
       "[[0.06, -0.03], [-0.08, 0.04], [0.05, -0.025]] (0 when only a is given)", false,
       "as many as a; at rest at t = 0", "cosine coefficients, as a"},
      {"trajectory.path", "retimed", "table", "", "required", false, "any type but retimed",
       "the geometric path, with a type and its keys (cpmsim retime --scenario-out writes it)"},
      {"trajectory.timing", "retimed", "table", "", "required", false, "",
       "the path's timing s(t) at knots"},

      // [trajectory.timing]
      {"trajectory.timing.time", "", "array of numbers", "s", "required", false,
       "finite, increasing from 0", "the knots' times"},
      {"trajectory.timing.s", "", "array of numbers", "", "required", false,
       "finite, from 0 to the path's length", "the path parameter at each knot"},
      {"trajectory.timing.s_dot", "", "array of numbers", "1/s", "required", false, "finite",
       "ds/dt at each knot"},
      {"trajectory.timing.s_ddot", "", "array of numbers", "1/s^2", "required", false, "finite",
       "d2s/dt2 at each knot"},

      // [controller]: the keys of each law.
      {"controller.type", "", "string", "", "\"computed_torque\"", true,
       "\"pd\", \"pd_gravity\", \"pd_feedforward\", \"computed_torque\", \"adaptive\", "
       "\"sliding_mode\" or \"anfis_pd\"",
       "the control law (docs/control.md, docs/anfis.md)"},
      {"controller.kp", laws, kPerSlider, "N/m (computed_torque: 1/s^2)", "Table 3's for the type",
       false, ">= 0", "position gain (anfis_pd: PD's)"},
      {"controller.kd", laws, kPerSlider, "N s/m (computed_torque: 1/s)", "Table 3's for the type",
       false, ">= 0", "velocity gain (anfis_pd: PD's)"},
      {"controller.friction_compensation", laws, "boolean", "", "false", true, "",
       "add [robot]'s friction f_v v + F_C tanh(v / friction_smoothing) to the law's force"},
      {"controller.friction_velocity", laws, "string", "", "\"desired\"", true,
       "\"desired\" or \"measured\"", "the velocity v of the compensation: q_d' or q' as sensed"},
      {"controller.friction_smoothing", laws, "number", "m/s", "0.001", true, "> 0",
       "v_eps of the compensation's smooth sign tanh(v / v_eps)"},
      {"controller.anfis_model", laws, "string", "", "required by anfis_pd", false,
       "a file of cpmsim train-anfis, relative to the scenario",
       "the ANFIS networks of anfis_pd (the other laws ignore it)"},
      {"controller.lambda", "adaptive sliding_mode", kPerSlider, "1/s", "25.0", true, "> 0",
       "the sliding surface s = e' + lambda e"},
      {"controller.kd", "adaptive", kPerSlider, "N s/m", "250.0", true, ">= 0", "the gain on s"},
      {"controller.gain", "adaptive", "10 numbers", "", "scaled to each parameter", false,
       ">= 0 (0: not adapted)", "the adaptation gain P, in theta's order (A, B, C, E, f_v x3, F_C x3)"},
      {"controller.initial_estimates", "adaptive", "10 numbers", "", "[robot]'s theta", false,
       "finite", "theta_hat(0)"},
      {"controller.lower_bounds", "adaptive", "10 numbers", "", "see docs/control.md", false,
       "finite", "the projection box's lower bounds"},
      {"controller.upper_bounds", "adaptive", "10 numbers", "", "see docs/control.md", false,
       "finite", "the projection box's upper bounds"},
      {"controller.dead_zone", "adaptive", "number", "m/s", "0.0", true, ">= 0",
       "no adaptation while |s| <= this"},
      {"controller.kd", "sliding_mode", kPerSlider, "N s/m", "100.0", true, ">= 0", "the gain on s"},
      {"controller.rho", "sliding_mode", kPerSlider, "N", "half the model's E", false, ">= 0",
       "the bound on the model's error force"},
      {"controller.eta", "sliding_mode", kPerSlider, "N", "1.0", true, ">= 0", "the reaching margin"},
      {"controller.phi", "sliding_mode", kPerSlider, "m/s", "0.02", true, ">= 0 (0: sign(s))",
       "the boundary layer's width"},

      // [simulation]
      {"simulation.dt", "", "number", "s", "0.0001", true, "> 0", "the RK4 step"},
      {"simulation.sample_rate", "", "number", "Hz", "1000.0", true,
       "> 0, its period a whole multiple of dt", "the trace's and the metrics' samples per second"},
      {"simulation.settle_time", "", "number", "s", "0.3", true, ">= 0",
       "start of the window of max_position_error_after_settle"},
      {"simulation.settle_band", "", "number", "m", "0.0001", true, "> 0",
       "a move has settled once |e| stays within it (docs/sizing.md)"},
      {"simulation.control_rate", "", "number", "Hz", "0.0", true, ">= 0 (0: continuous)",
       "the law at every RK4 stage (0), or sampled with a zero-order hold"},
      {"simulation.duration", "", "number", "s", "the trajectory's", false,
       "> 0, a whole number of sample periods", "the run's length"},
      {"simulation.initial_position", "", "[x, y, z]", "m", "the trajectory's start", false,
       "finite, reachable", "the platform's position at t = 0"},
      {"simulation.initial_velocity", "", "[x, y, z]", "m/s", "[0.0, 0.0, 0.0]", true, "finite",
       "the platform's velocity at t = 0"},
      {"simulation.singularity_margin", "", "number", "", "0.01", true, "[0, 1)",
       "the run stops when a limb's |sin(th_i1 - th_i2)| falls below it"},

      // [sensors]
      {"sensors.position_resolution", "", "number", "m", "0.0", true, ">= 0 (0: none)",
       "the encoders' quantum (1e-6: 1 um)"},
      {"sensors.position_noise", "", "number", "m", "0.0", true, ">= 0 (0: none)",
       "standard deviation of Gaussian noise on the positions"},
      {"sensors.seed", "", "integer", "", "0", true, ">= 0", "of the noise"},
      {"sensors.velocity", "", "string", "", "\"exact\"", true, "\"exact\" or \"difference\"",
       "the velocity the law reads: exact, or the backward difference of the sensed positions"},
      {"sensors.velocity_cutoff", "", "number", "Hz", "0.0", true, ">= 0, below control_rate / 2",
       "first-order low-pass of the difference (0: none)"},

      // [uncertainty]
      {"uncertainty.KEY", "", "distribution", "the key's", "", false,
       "{normal = [mean, sd]}, {uniform = [low, high]}, {lognormal = [mu, sigma]} or "
       "{truncated_normal = [mean, sd, low, high]}, optionally with relative_to = \"KEY\"",
       "KEY (a dotted key, quoted: \"plant.m4\") drawn per run; relative_to: the draw is a factor on "
       "another key's draw"},
      {"uncertainty.correlation", "", "[[\"KEY\", \"KEY\", rho], ...]", "", "none", false,
       "|rho| < 1, positive definite", "rank correlations between draws (a Gaussian copula)"},
  };
}

}  // namespace

const std::vector<ScenarioKey>& scenario_keys() {
  static const std::vector<ScenarioKey> keys = make_keys();
  return keys;
}

bool scenario_key_applies(std::string_view when, std::string_view variant) {
  if (when.empty()) return true;
  std::size_t begin = 0;
  while (begin <= when.size()) {
    const std::size_t end = std::min(when.find(' ', begin), when.size());
    if (when.substr(begin, end - begin) == variant) return true;
    begin = end + 1;
  }
  return false;
}

std::vector<std::string_view> scenario_table_keys(std::string_view table, std::string_view variant) {
  std::vector<std::string_view> names;
  for (const ScenarioKey& k : scenario_keys()) {
    std::string_view name = k.key;
    if (!table.empty()) {
      if (name.size() <= table.size() + 1 || name.substr(0, table.size()) != table ||
          name[table.size()] != '.') {
        continue;
      }
      name.remove_prefix(table.size() + 1);
    }
    if (name.find('.') != std::string_view::npos || name == "KEY") continue;
    if (!variant.empty() && !scenario_key_applies(k.when, variant)) continue;
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

}  // namespace cpmsim
