#include "cpmsim/study/paper.hpp"

#include <algorithm>
#include <numeric>

#include <fmt/format.h>

#include "cpmsim/study/batch.hpp"

namespace cpmsim {

std::vector<Table3Result> run_table3(const SimulationOptions& options, unsigned threads,
                                     const PlantSpec& plant) {
  validate(plant);
  const auto& rows = paper_table3();
  std::vector<Table3Result> out(rows.size());
  // Each run is independent and writes its own slot: the same results on any thread count.
  BatchOptions batch;
  batch.threads = threads;
  parallel_for(
      rows.size(),
      [&](std::size_t i) {
        Scenario sc = paper_scenario(rows[i].type);
        sc.simulation = options;
        sc.plant = plant;
        out[i] = {rows[i], simulate(job_from_scenario(sc))};
      },
      batch);
  return out;
}

namespace {

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// "0.554 to 0.661 times" (or "1.069 times" for one value), at the table's 3 decimals (3 digits
// below 0.001).
std::string ratio_range(const std::vector<double>& ratios) {
  const auto [lo, hi] = std::minmax_element(ratios.begin(), ratios.end());
  const auto str = [](double r) {
    return r < 1e-3 ? fmt::format("{:.3g}", r) : fmt::format("{:.3f}", r);
  };
  const std::string a = str(*lo), b = str(*hi);
  return (a == b ? a : a + " to " + b) + " times";
}

// "The <what> RSMEs are all lower than the paper's: 0.554 to 0.661 times." or, mixed, "The
// <what> RSMEs are 0.865 to 1.163 times the paper's: higher for a, b; lower for c."
std::string ratio_sentence(const char* what, const std::vector<std::string>& names,
                           const std::vector<double>& ratios) {
  std::vector<std::string> higher, lower, equal;
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    (ratios[i] > 1.0 ? higher : ratios[i] < 1.0 ? lower : equal).push_back(names[i]);
  }
  const std::string range = ratio_range(ratios);
  if (lower.size() == ratios.size()) {
    return fmt::format("The {} RSMEs are all lower than the paper's: {}.", what, range);
  }
  if (higher.size() == ratios.size()) {
    return fmt::format("The {} RSMEs are all higher than the paper's: {}.", what, range);
  }
  std::vector<std::string> parts;
  if (!higher.empty()) parts.push_back("higher for " + join(higher));
  if (!lower.empty()) parts.push_back("lower for " + join(lower));
  if (!equal.empty()) parts.push_back("equal for " + join(equal));
  std::string list;
  for (const std::string& p : parts) list += (list.empty() ? "" : "; ") + p;
  return fmt::format("The {} RSMEs are {} the paper's: {}.", what, range, list);
}

}  // namespace

std::vector<std::string> table3_conclusions(const std::vector<Table3Result>& rows) {
  std::vector<std::string> out;
  std::vector<const Table3Result*> done;
  for (const Table3Result& r : rows) {
    if (r.result.status.ok()) {
      done.push_back(&r);
    } else {
      out.push_back(fmt::format("{} stopped ({}) at t = {} s: left out of the comparison.",
                                controller_name(r.paper.type), status_name(r.result.status.code),
                                r.result.status.time));
    }
  }
  if (done.size() < 2) {
    out.push_back("Fewer than two runs completed: nothing to compare with the paper's order.");
    return out;
  }
  std::vector<std::string> names;
  std::vector<double> pos, vel;
  for (const Table3Result* r : done) {
    names.emplace_back(controller_name(r->paper.type));
    pos.push_back(r->result.metrics.position_rsme / r->paper.position_rsme);
    vel.push_back(r->result.metrics.velocity_rsme / r->paper.velocity_rsme);
  }
  // Worst (largest position RSME) to best, here and in the paper.
  const auto worst_to_best = [&](auto rsme) {
    std::vector<std::size_t> idx(done.size());
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::size_t a, std::size_t b) { return rsme(a) > rsme(b); });
    std::vector<std::string> order;
    for (std::size_t i : idx) order.push_back(names[i]);
    return order;
  };
  const std::vector<std::string> ours =
      worst_to_best([&](std::size_t i) { return done[i]->result.metrics.position_rsme; });
  const std::vector<std::string> paper =
      worst_to_best([&](std::size_t i) { return done[i]->paper.position_rsme; });
  if (ours == paper) {
    out.push_back(fmt::format("Position RSMEs come out in the paper's order, worst to best: {}.",
                              join(ours)));
  } else {
    out.push_back(fmt::format(
        "Position RSMEs do not come out in the paper's order: worst to best, here {}; in the "
        "paper {}.",
        join(ours), join(paper)));
  }
  out.push_back(ratio_sentence("position", names, pos));
  out.push_back(ratio_sentence("velocity", names, vel));
  // How much of each velocity RSME the first samples make (runs with a trace).
  double lo = 1.0, hi = 0.0, edot0 = 0.0;
  std::size_t early = 0, samples = 0;
  bool any = false;
  for (const Table3Result* r : done) {
    const Trace& tr = r->result.trace;
    double head = 0.0, all = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < tr.size(); ++k) {
      const double v2 = tr.edot[k].squaredNorm();
      all += v2;
      if (tr.t[k] < kTable3Transient - 1e-12) {
        head += v2;
        ++n;
      }
    }
    if (!(all > 0.0)) continue;
    any = true;
    lo = std::min(lo, head / all);
    hi = std::max(hi, head / all);
    edot0 = std::max(edot0, tr.edot[0].norm());
    early = n;
    samples = tr.size();
  }
  if (any) {
    const std::string a = fmt::format("{:.0f}", 100.0 * lo), b = fmt::format("{:.0f}", 100.0 * hi);
    std::string s = fmt::format(
        "The samples before t = {} s ({} of {}) hold {}% of each run's sum of |e_dot|^2 "
        "(|e_dot(0)| = {:.4f} m/s)",
        kTable3Transient, early, samples, a == b ? a : a + "-" + b, edot0);
    s += lo >= 0.5 ? ", so the velocity RSMEs depend mostly on how densely those first samples "
                     "are taken."
                   : ".";
    out.push_back(s);
  }
  out.push_back(
      "The paper (Matlab) states neither its sample times nor its integrator; we sample "
      "uniformly and report the difference rather than fit it (see README, 'Table 3').");
  return out;
}

}  // namespace cpmsim
