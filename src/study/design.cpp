#include "cpmsim/study/design.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <tuple>
#include <utility>

#include <fmt/format.h>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/utils/multi_objective.hpp>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/dynamics/joint_forces.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/numeric.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/design_journal.hpp"
#include "cpmsim/study/feasibility.hpp"
#include "cpmsim/study/progress.hpp"
#include "cpmsim/study/workspace.hpp"

namespace cpmsim {

namespace {

// The score of an infeasible design on every objective, plus its violation (module comment).
constexpr double kInfeasible = 1e9;

const char* const kObjectiveNames[] = {"workspace_volume", "peak_force", "min_singularity",
                                       "mass_condition", "joint_force"};

const char* const kDesignKeys[] = {"robot.L", "robot.L1", "robot.L2", "robot.D",
                                   "robot.m1", "robot.m2", "robot.m3", "robot.m4"};

double* robot_field(RobotParams& r, const std::string& key) {
  if (key == "robot.L") return &r.L;
  if (key == "robot.L1") return &r.L1;
  if (key == "robot.L2") return &r.L2;
  if (key == "robot.D") return &r.D;
  if (key == "robot.m1") return &r.m1;
  if (key == "robot.m2") return &r.m2;
  if (key == "robot.m3") return &r.m3;
  if (key == "robot.m4") return &r.m4;
  return nullptr;
}

std::string key_list() {
  std::string out;
  for (const char* k : kDesignKeys) out += (out.empty() ? "" : ", ") + std::string(k);
  return out;
}

// What every evaluation shares: the scenario, the options, and the path, which no design changes:
// q_d at every RK4 step time (the constraint) and the state at every sample time (the scores).
struct DesignContext {
  Scenario scenario;
  DesignOptions options;
  double margin = 0.0;
  std::vector<Eigen::Vector3d> steps;
  std::vector<TrajectoryPoint> samples;
  bool needs_path_scores = false;
  mutable std::atomic<std::uint64_t> resumed{0};  // evaluations read from the journal
};

DesignEvaluation compute(const DesignContext& c, const std::vector<double>& x) {
  DesignEvaluation e;
  e.x = x;
  e.objectives.assign(c.options.objectives.size(), kNaN);
  const Scenario sc = design_scenario(c.scenario, c.options, x);
  const RobotParams robot = force_robot_params(sc, ForceRobot::plant);
  std::optional<Model> model;
  try {
    model.emplace(robot);
  } catch (const InputError&) {
    e.violation = 1.0;  // lengths no robot has (L1 + L2 overflowing, a bad D): nothing to score
    return e;
  }
  std::size_t outside = 0;
  for (const Eigen::Vector3d& q : c.steps) {
    if (!workspace_contains(robot, c.margin, q)) ++outside;
  }
  if (outside > 0) {
    e.violation = static_cast<double>(outside) / static_cast<double>(c.steps.size());
    return e;
  }
  double peak_force = 0.0, min_measure = std::numeric_limits<double>::infinity();
  double max_cond = 0.0, joint_peak = 0.0;
  if (c.needs_path_scores) {
    DynamicsData data;
    JointForces jf;
    for (const TrajectoryPoint& p : c.samples) {
      Eigen::Vector3d F;
      if (inverse_dynamics(*model, p.q, p.qd, p.qdd, data, F) != KinematicsStatus::ok) {
        // Inside the usable workspace by the annulus test but not by the inverse kinematics
        // (rounding at the margin): not a design to trust.
        e.violation = 1.0 / static_cast<double>(c.steps.size());
        return e;
      }
      for (int i = 0; i < 3; ++i) min_measure = std::min(min_measure, singularity_measure(data.kin, i));
      max_cond = std::max(max_cond, mass_condition(data.terms.M));
      joint_forces_from_kinematics(*model, data.kin, p.qd, p.qdd, F, jf);
      for (const Eigen::Matrix3d* m : {&jf.A, &jf.M, &jf.B}) {
        joint_peak = std::max(joint_peak, m->colwise().norm().maxCoeff());
      }
      F += robot_friction(sc, ForceRobot::plant, p.qd);
      peak_force = std::max(peak_force, F.cwiseAbs().maxCoeff());
    }
  }
  e.feasible = true;
  for (std::size_t k = 0; k < c.options.objectives.size(); ++k) {
    double& v = e.objectives[k];
    switch (c.options.objectives[k]) {
      case DesignObjective::workspace_volume: {
        WorkspaceOptions wo;
        wo.resolution = c.options.resolution;
        wo.refine = c.options.refine;
        wo.margin = c.margin;
        wo.keep_points = false;
        wo.measures = false;
        wo.threads = 1;  // the candidates run in parallel already
        v = compute_workspace(robot, sc.actuators.max_force, wo).volume;
        break;
      }
      case DesignObjective::peak_force:
        v = peak_force;
        break;
      case DesignObjective::min_singularity:
        v = min_measure;
        break;
      case DesignObjective::mass_condition:
        v = max_cond;
        break;
      case DesignObjective::joint_force:
        v = joint_peak;
        break;
    }
  }
  return e;
}

// An evaluation: from the journal when it holds the design (its exact bits), else computed and
// appended to it.
DesignEvaluation evaluate(const DesignContext& c, const std::vector<double>& x) {
  DesignJournal* journal = c.options.journal;
  if (journal != nullptr) {
    if (const DesignEvaluation* e = journal->find(x)) {
      c.resumed.fetch_add(1, std::memory_order_relaxed);
      return *e;
    }
  }
  DesignEvaluation e = compute(c, x);
  if (journal != nullptr) journal->record(e);
  return e;
}

// The minimised scores pagmo sees.
pagmo::vector_double scores(const DesignContext& c, const DesignEvaluation& e) {
  pagmo::vector_double f(e.objectives.size());
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double v = e.objectives[k];
    if (!e.feasible || !std::isfinite(v)) {
      f[k] = kInfeasible + (e.feasible ? 1.0 : e.violation);
    } else {
      f[k] = design_objective_maximised(c.options.objectives[k]) ? -v : v;
    }
  }
  return f;
}

// pagmo's user-defined problem: a thin handle on the shared context.
struct DesignProblem {
  std::shared_ptr<const DesignContext> context;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    return scores(*context, evaluate(*context, x));
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    pagmo::vector_double lo, hi;
    for (const DesignVariable& v : context->options.vary) {
      lo.push_back(v.min);
      hi.push_back(v.max);
    }
    return {lo, hi};
  }
  pagmo::vector_double::size_type get_nobj() const { return context->options.objectives.size(); }
  std::string get_name() const { return "cpmsim design"; }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::constant; }
};

// pagmo's batch evaluator: a generation's candidates scored on the study's threads, each result
// in its own slot (so the thread count changes nothing), advancing the command's progress bar.
struct DesignBatch {
  std::shared_ptr<const DesignContext> context;
  unsigned threads = 0;
  Progress* progress = nullptr;

  pagmo::vector_double operator()(const pagmo::problem& p, const pagmo::vector_double& dvs) const {
    const std::size_t nx = p.get_nx(), nf = p.get_nf();
    const std::size_t n = dvs.size() / nx;
    pagmo::vector_double out(n * nf);
    BatchOptions b;
    b.threads = threads;
    b.overall = progress;
    parallel_for(
        n,
        [&](std::size_t i) {
          const std::vector<double> x(dvs.begin() + static_cast<std::ptrdiff_t>(i * nx),
                                      dvs.begin() + static_cast<std::ptrdiff_t>((i + 1) * nx));
          const pagmo::vector_double f = scores(*context, evaluate(*context, x));
          std::copy(f.begin(), f.end(), out.begin() + static_cast<std::ptrdiff_t>(i * nf));
        },
        b);
    return out;
  }
  std::string get_name() const { return "cpmsim design batch"; }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::basic; }
};

void check_options(const Scenario& sc, const DesignOptions& o) {
  if (o.vary.empty()) {
    throw InputError(fmt::format("--vary: give at least one design key to vary, KEY=MIN:MAX with "
                                 "KEY one of {}",
                                 key_list()),
                     "--vary");
  }
  std::set<std::string> keys;
  for (const DesignVariable& v : o.vary) {
    if (!keys.insert(v.key).second) {
      throw InputError(fmt::format("--vary {}: given twice; vary each key once", v.key), "--vary");
    }
  }
  if (o.objectives.empty()) {
    throw InputError("--objectives: give at least one of workspace_volume, peak_force, "
                     "min_singularity, mass_condition, joint_force",
                     "--objectives");
  }
  std::set<DesignObjective> objectives(o.objectives.begin(), o.objectives.end());
  if (objectives.size() != o.objectives.size()) {
    throw InputError("--objectives: an objective is given twice", "--objectives");
  }
  if (o.objectives.size() >= 2 && (o.population < 8 || o.population % 4 != 0)) {
    throw InputError(fmt::format("--population = {}: NSGA-II needs a multiple of 4, at least 8",
                                 o.population),
                     "--population");
  }
  if (o.objectives.size() == 1 && o.population < 2) {
    throw InputError(fmt::format("--population = {}: must be at least 2", o.population),
                     "--population");
  }
  if (o.generations < 1) {
    throw InputError("--generations = 0: must be at least 1", "--generations");
  }
  if (sc.plant.robot) {
    throw InputError("[plant] has robot keys of its own: a design changes the robot that is built, "
                     "[robot]; give the plant's lengths and masses in [robot] for a design study",
                     "plant");
  }
  const bool masses = std::any_of(o.vary.begin(), o.vary.end(), [](const DesignVariable& v) {
    return v.key.size() == 8 && v.key.compare(0, 7, "robot.m") == 0;
  });
  for (const auto& [density, option, mass] :
       {std::tuple<const std::optional<double>&, const char*, const char*>{o.link1_density,
                                                                          "--link1-density", "robot.m1"},
        {o.link2_density, "--link2-density", "robot.m2"}}) {
    if (!density) continue;
    if (!(*density > 0.0) || !std::isfinite(*density)) {
      throw InputError(fmt::format("{} = {}: must be a finite number > 0 [kg/m]", option, *density),
                       option);
    }
    if (keys.count(mass) > 0) {
      throw InputError(fmt::format("{} and --vary {}: the density gives the mass; vary one of them",
                                   option, mass),
                       option);
    }
  }
  const bool densities = o.link1_density || o.link2_density;
  if (sc.robot.base && (masses || densities || objectives.count(DesignObjective::joint_force) > 0)) {
    throw InputError("[robot] is given by its base parameters (A, B, C, E): varying its masses, "
                     "deriving them from densities or scoring joint forces needs m1 ... m4",
                     "robot");
  }
}

}  // namespace

const char* design_objective_name(DesignObjective o) {
  return kObjectiveNames[static_cast<int>(o)];
}

DesignObjective design_objective_from_name(const std::string& name, const std::string& option) {
  for (int i = 0; i < 5; ++i) {
    if (name == kObjectiveNames[i]) return static_cast<DesignObjective>(i);
  }
  throw InputError(fmt::format("{} {}: expected workspace_volume, peak_force, min_singularity, "
                               "mass_condition or joint_force",
                               option, name),
                   option);
}

std::vector<DesignObjective> parse_design_objectives(const std::string& list, const std::string& option) {
  std::vector<DesignObjective> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    if (comma > start) out.push_back(design_objective_from_name(list.substr(start, comma - start), option));
    start = comma + 1;
  }
  return out;
}

bool design_objective_maximised(DesignObjective o) {
  return o == DesignObjective::workspace_volume || o == DesignObjective::min_singularity;
}

const char* design_objective_unit(DesignObjective o) {
  switch (o) {
    case DesignObjective::workspace_volume:
      return "m^3";
    case DesignObjective::peak_force:
    case DesignObjective::joint_force:
      return "N";
    case DesignObjective::min_singularity:
    case DesignObjective::mass_condition:
      return "";
  }
  return "";
}

const char* design_key_unit(const std::string& key) {
  return key.compare(0, 7, "robot.m") == 0 ? "kg" : "m";
}

DesignVariable parse_design_variable(const std::string& text) {
  const std::size_t eq = text.find('=');
  const std::size_t colon = text.find(':', eq == std::string::npos ? 0 : eq);
  const auto fail = [&](const std::string& why) {
    throw InputError(fmt::format("--vary {}: {}", text, why), "--vary");
  };
  if (eq == std::string::npos || colon == std::string::npos) {
    fail("expected KEY=MIN:MAX, e.g. robot.L1=0.35:0.65");
  }
  DesignVariable v;
  v.key = text.substr(0, eq);
  RobotParams probe;
  if (robot_field(probe, v.key) == nullptr) fail("the key is not a design key; expected one of " + key_list());
  const auto number = [&](const std::string& s, const char* what) {
    std::size_t used = 0;
    double d = kNaN;
    try {
      d = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != s.size() || !std::isfinite(d)) {
      fail(fmt::format("the {} '{}' is not a finite number", what, s));
    }
    return d;
  };
  v.min = number(text.substr(eq + 1, colon - eq - 1), "minimum");
  v.max = number(text.substr(colon + 1), "maximum");
  if (!(v.min < v.max)) fail("the minimum must be below the maximum");
  if (!(v.min > 0.0)) fail("lengths and masses must be > 0: the minimum must be > 0");
  return v;
}

Scenario design_scenario(const Scenario& scenario, const DesignOptions& options,
                         const std::vector<double>& x) {
  Scenario sc = scenario;
  for (std::size_t i = 0; i < options.vary.size() && i < x.size(); ++i) {
    *robot_field(sc.robot, options.vary[i].key) = x[i];
  }
  if (options.link1_density) sc.robot.m1 = *options.link1_density * sc.robot.L1;
  if (options.link2_density) sc.robot.m2 = *options.link2_density * sc.robot.L2;
  return sc;
}

bool design_dominates(const std::vector<DesignObjective>& objectives, const std::vector<double>& a,
                      const std::vector<double>& b) {
  bool better = false;
  for (std::size_t k = 0; k < objectives.size(); ++k) {
    const double s = design_objective_maximised(objectives[k]) ? -1.0 : 1.0;
    if (s * a[k] > s * b[k]) return false;
    if (s * a[k] < s * b[k]) better = true;
  }
  return better;
}

std::optional<std::size_t> design_knee(const DesignOptions& o, const DesignResult& r) {
  if (r.front.empty()) return std::nullopt;
  const std::size_t n = r.front.size(), m = o.objectives.size();
  std::vector<double> best(m), worst(m);
  for (std::size_t k = 0; k < m; ++k) {
    const double s = design_objective_maximised(o.objectives[k]) ? -1.0 : 1.0;  // minimised
    best[k] = worst[k] = s * r.front[0].objectives[k];
    for (const DesignEvaluation& e : r.front) {
      best[k] = std::min(best[k], s * e.objectives[k]);
      worst[k] = std::max(worst[k], s * e.objectives[k]);
    }
  }
  std::size_t knee = 0;
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    double d2 = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      if (!(worst[k] > best[k])) continue;
      const double s = design_objective_maximised(o.objectives[k]) ? -1.0 : 1.0;
      const double u = (s * r.front[i].objectives[k] - best[k]) / (worst[k] - best[k]);
      d2 += u * u;
    }
    if (d2 < nearest) {
      nearest = d2;
      knee = i;
    }
  }
  return knee;
}

namespace {

void check_grid_options(double margin, const DesignOptions& o) {
  if (!(margin >= 0.0 && margin < 1.0)) {
    throw InputError(fmt::format("--margin = {}: must be in [0, 1)", margin), "--margin");
  }
  if (!(o.resolution > 0.0) || !std::isfinite(o.resolution)) {
    throw InputError(fmt::format("--resolution = {} m: must be a finite number > 0", o.resolution),
                     "--resolution");
  }
  if (o.refine < 0 || o.refine > 6) {
    throw InputError(fmt::format("--refine = {}: must be an integer from 0 to 6", o.refine), "--refine");
  }
}

std::shared_ptr<DesignContext> make_context(const Scenario& sc, const DesignOptions& o) {
  auto c = std::make_shared<DesignContext>();
  c->scenario = sc;
  c->options = o;
  c->options.cancel = nullptr;
  c->margin = workspace_margin(sc, o.margin);
  check_grid_options(c->margin, o);
  const SimulationPlan plan = plan_simulation(sc.simulation, sc.trajectory.duration());
  c->steps.reserve(static_cast<std::size_t>(plan.total_steps) + 1);
  for (std::int64_t k = 0; k <= plan.total_steps; ++k) {
    c->steps.push_back(sc.trajectory.at(static_cast<double>(k) * sc.simulation.dt).q);
  }
  const double period = sc.simulation.dt * static_cast<double>(plan.steps_per_sample);
  c->samples.reserve(plan.samples);
  for (std::size_t k = 0; k < plan.samples; ++k) {
    c->samples.push_back(sc.trajectory.at(static_cast<double>(k) * period));
  }
  c->needs_path_scores = std::any_of(o.objectives.begin(), o.objectives.end(), [](DesignObjective d) {
    return d != DesignObjective::workspace_volume;
  });
  return c;
}

}  // namespace

DesignEvaluation evaluate_design(const Scenario& scenario, const DesignOptions& options,
                                 const std::vector<double>& x) {
  return evaluate(*make_context(scenario, options), x);
}

void check_design_options(const Scenario& sc, const DesignOptions& o) {
  check_options(sc, o);
  check_grid_options(workspace_margin(sc, o.margin), o);
}

DesignResult optimise_design(const Scenario& sc, const DesignOptions& o) {
  check_options(sc, o);
  const std::shared_ptr<const DesignContext> context = make_context(sc, o);
  DesignResult r;
  r.margin = context->margin;
  std::vector<double> base_x;
  for (const DesignVariable& v : o.vary) {
    RobotParams copy = sc.robot;
    base_x.push_back(*robot_field(copy, v.key));
  }
  r.baseline = evaluate(*context, base_x);

  Progress progress(stderr);
  if (o.progress) progress.begin(static_cast<std::size_t>(o.population) * (o.generations + 1), "design");
  const pagmo::problem problem{DesignProblem{context}};
  const pagmo::bfe batch{DesignBatch{context, o.threads, o.progress ? &progress : nullptr}};
  // pagmo takes 32-bit seeds: the two halves of ours, mixed.
  const auto seed = static_cast<unsigned>((o.seed ^ (o.seed >> 32)) & 0xffffffffu);
  pagmo::population pop{problem, batch, o.population, seed};
  pagmo::algorithm algo;
  if (o.objectives.size() >= 2) {
    pagmo::nsga2 nsga2{1u, 0.95, 10.0, 0.01, 50.0, seed};
    nsga2.set_bfe(batch);
    algo = pagmo::algorithm{nsga2};
  } else {
    pagmo::pso_gen pso{1u, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, false, seed};
    pso.set_bfe(batch);
    algo = pagmo::algorithm{pso};
  }
  for (unsigned g = 0; g < o.generations; ++g) {
    if (o.cancel != nullptr && o.cancel->load()) {
      r.cancelled = true;
      break;
    }
    if (o.progress) progress.set_label(fmt::format("generation {}/{}", g + 1, o.generations));
    pop = algo.evolve(pop);
    ++r.generations;
  }
  progress.finish();
  // The initial population, one offspring per member a generation, and the baseline.
  r.evaluations = static_cast<std::uint64_t>(o.population) * (r.generations + 1) + 1;
  r.resumed_evaluations = context->resumed.load();
  if (o.journal != nullptr) o.journal->sync();

  // The front: the first non-dominated front of the final population, its feasible members,
  // each design once. A feasible design's scores are its figures, negated where maximised
  // (exactly: a negation rounds nothing), so none is evaluated again.
  const std::vector<pagmo::vector_double>& f = pop.get_f();
  const std::vector<pagmo::vector_double>& xs = pop.get_x();
  std::vector<std::size_t> first;
  if (o.objectives.size() >= 2) {
    const pagmo::fnds_return_type sorted = pagmo::fast_non_dominated_sorting(f);
    first.assign(std::get<0>(sorted)[0].begin(), std::get<0>(sorted)[0].end());
  } else {
    first.push_back(pop.best_idx());
  }
  std::set<std::vector<double>> seen;
  for (std::size_t i : first) {
    if (std::any_of(f[i].begin(), f[i].end(), [](double v) { return v >= kInfeasible; })) continue;
    if (!seen.insert(xs[i]).second) continue;
    DesignEvaluation e;
    e.x = xs[i];
    e.feasible = true;
    for (std::size_t k = 0; k < o.objectives.size(); ++k) {
      e.objectives.push_back(design_objective_maximised(o.objectives[k]) ? -f[i][k] : f[i][k]);
    }
    r.front.push_back(std::move(e));
  }
  // The first objective's order (its better end first), then the design's for ties.
  const bool max_first = design_objective_maximised(o.objectives[0]);
  std::sort(r.front.begin(), r.front.end(), [&](const DesignEvaluation& a, const DesignEvaluation& b) {
    if (a.objectives[0] != b.objectives[0]) {
      return max_first ? a.objectives[0] > b.objectives[0] : a.objectives[0] < b.objectives[0];
    }
    return a.x < b.x;
  });
  if (r.baseline.feasible) {
    for (const DesignEvaluation& m : r.front) {
      if (design_dominates(o.objectives, m.objectives, r.baseline.objectives)) ++r.baseline_dominated_by;
    }
  }
  return r;
}

}  // namespace cpmsim
