#include "cpmsim/control/anfis_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

namespace {

constexpr const char* kSchema = "cpmsim-anfis/1";

[[noreturn]] void bad(const std::string& source, const std::string& key, const std::string& what) {
  throw InputError(fmt::format("{}: {}: {}", source, key, what), key);
}

}  // namespace

AnfisSamples anfis_samples(const Measurements& data, double cutoff_hz) {
  const double dt = data.dt;
  const std::size_t n = data.t.size();
  if (!(cutoff_hz > 0.0) || !std::isfinite(cutoff_hz) || !(cutoff_hz < 0.5 / dt)) {
    throw InputError(fmt::format("--cutoff = {} Hz: must be in (0, {}) (half the sampling rate)",
                                 cutoff_hz, 0.5 / dt),
                     "cutoff");
  }
  const std::size_t edge = static_cast<std::size_t>(std::ceil(6.0 / (cutoff_hz * dt))) + 2;
  const int decimation = std::max(1, static_cast<int>(std::floor(1.0 / (10.0 * cutoff_hz * dt))));
  if (n < 2 * edge + 20) {
    throw InputError(fmt::format(
        "{}: {} samples ({} s): too short for the cut-off {} Hz, whose filter drops {} s at "
        "either end",
        data.source, n, dt * static_cast<double>(n - 1), cutoff_hz, dt * static_cast<double>(edge)));
  }
  std::array<std::vector<double>, 3> qf, ff;
  for (int i = 0; i < 3; ++i) {
    std::vector<double> v(n), f(n);
    for (std::size_t k = 0; k < n; ++k) {
      v[k] = data.q[k][i];
      f[k] = data.force[k][i];
    }
    qf[static_cast<std::size_t>(i)] = zero_phase_lowpass(v, cutoff_hz, dt);
    ff[static_cast<std::size_t>(i)] = zero_phase_lowpass(f, cutoff_hz, dt);
  }
  std::vector<std::size_t> keep;
  for (std::size_t k = edge; k + edge < n; k += static_cast<std::size_t>(decimation)) keep.push_back(k);
  AnfisSamples s;
  s.motion.resize(static_cast<Eigen::Index>(keep.size()), kAnfisMotionSignals);
  s.force.resize(static_cast<Eigen::Index>(keep.size()), 3);
  const double inv12dt = 1.0 / (12.0 * dt), inv12dt2 = 1.0 / (12.0 * dt * dt);
  for (std::size_t j = 0; j < keep.size(); ++j) {
    const std::size_t k = keep[j];
    const Eigen::Index row = static_cast<Eigen::Index>(j);
    for (int i = 0; i < 3; ++i) {
      const auto& v = qf[static_cast<std::size_t>(i)];
      s.motion(row, i) = v[k];
      s.motion(row, 3 + i) = (v[k - 2] - 8.0 * v[k - 1] + 8.0 * v[k + 1] - v[k + 2]) * inv12dt;
      s.motion(row, 6 + i) =
          (-v[k - 2] + 16.0 * v[k - 1] - 30.0 * v[k] + 16.0 * v[k + 1] - v[k + 2]) * inv12dt2;
      s.force(row, i) = ff[static_cast<std::size_t>(i)][k];
    }
  }
  return s;
}

void validate(const AnfisFeedforwardOptions& options) {
  if (options.memberships < 1 || options.memberships > 9) {
    throw InputError(fmt::format("--membership = {}: expected 1 to 9 memberships per premise input",
                                 options.memberships),
                     "membership");
  }
  if (options.velocity_memberships < 0 || options.velocity_memberships > 9) {
    throw InputError(fmt::format("--velocity-membership = {}: expected 0 to 9",
                                 options.velocity_memberships),
                     "velocity_membership");
  }
  if (!(options.holdout >= 0.0 && options.holdout <= 0.9)) {
    throw InputError(fmt::format("--holdout = {}: expected a fraction in [0, 0.9]", options.holdout),
                     "holdout");
  }
  if (options.train.epochs < 0) {
    throw InputError(fmt::format("--epochs = {}: must be >= 0", options.train.epochs), "epochs");
  }
  if (!(options.train.ridge >= 0.0) || !std::isfinite(options.train.ridge)) {
    throw InputError(fmt::format("--ridge = {}: must be a finite number >= 0", options.train.ridge),
                     "ridge");
  }
}

AnfisFeedforward train_anfis_feedforward(const AnfisSamples& samples, double cutoff_hz,
                                         const std::string& source,
                                         const AnfisFeedforwardOptions& options) {
  validate(options);
  const Eigen::Index n = samples.motion.rows();
  const Eigen::Index nv = static_cast<Eigen::Index>(std::floor(options.holdout * static_cast<double>(n)));
  const Eigen::Index nt = n - nv;
  AnfisFeedforward model;
  model.inputs = options.inputs;
  model.memberships = options.memberships;
  model.velocity_memberships = options.inputs == AnfisInputs::positions ? options.velocity_memberships : 0;
  model.cutoff_hz = cutoff_hz;
  model.source = source;
  const int m = options.memberships;
  for (int i = 0; i < 3; ++i) {
    std::vector<int> signal, mfs;
    if (options.inputs == AnfisInputs::positions) {
      signal = {0, 1, 2, 3 + i, 6 + i};
      mfs = {m, m, m, options.velocity_memberships, 0};
    } else {
      signal = {i, 3 + i, 6 + i};
      mfs = {m, m, m};
    }
    Eigen::MatrixXd X(n, static_cast<Eigen::Index>(signal.size()));
    for (std::size_t k = 0; k < signal.size(); ++k) {
      X.col(static_cast<Eigen::Index>(k)) = samples.motion.col(signal[k]);
    }
    const Eigen::VectorXd t = samples.force.col(i);
    const Eigen::MatrixXd Xt = X.topRows(nt);
    const AnfisNetwork init = anfis_grid(signal, mfs, Xt);
    const AnfisTrainResult r = train_anfis(init, Xt, t.head(nt), X.bottomRows(nv), t.tail(nv),
                                           options.train);
    model.joint[static_cast<std::size_t>(i)] = r.net;
    model.training_rms[i] = r.training_rms;
    model.validation_rms[i] = nv > 0 ? r.validation_rms : 0.0;
    model.epochs_run[static_cast<std::size_t>(i)] = r.epochs_run;
    model.best_epoch[static_cast<std::size_t>(i)] = r.best_epoch;
  }
  return model;
}

nlohmann::json anfis_to_json(const AnfisFeedforward& model) {
  const auto vec = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  nlohmann::json j;
  j["schema"] = kSchema;
  j["inputs"] = anfis_inputs_name(model.inputs);
  j["memberships"] = model.memberships;
  j["velocity_memberships"] = model.velocity_memberships;
  j["cutoff_hz"] = model.cutoff_hz;
  j["source"] = model.source;
  j["joints"] = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    const AnfisNetwork& net = model.joint[static_cast<std::size_t>(i)];
    nlohmann::json jn;
    jn["joint"] = anfis_signal_name(i);
    jn["inputs"] = nlohmann::json::array();
    for (int k = 0; k < net.inputs(); ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      jn["inputs"].push_back({{"name", anfis_signal_name(net.signal[kk])},
                              {"offset", net.offset[k]},
                              {"scale", net.scale[k]},
                              {"centres", vec(net.centres[kk])},
                              {"widths", vec(net.widths[kk])}});
    }
    jn["consequents"] = nlohmann::json::array();
    for (Eigen::Index r = 0; r < net.consequents.rows(); ++r) {
      jn["consequents"].push_back(vec(net.consequents.row(r).transpose()));
    }
    jn["training_rms"] = model.training_rms[i];
    jn["validation_rms"] = model.validation_rms[i];
    jn["epochs_run"] = model.epochs_run[static_cast<std::size_t>(i)];
    jn["best_epoch"] = model.best_epoch[static_cast<std::size_t>(i)];
    j["joints"].push_back(jn);
  }
  return j;
}

namespace {

double finite_number(const nlohmann::json& j, const std::string& source, const std::string& key) {
  if (!j.is_number()) bad(source, key, fmt::format("{}: expected a number", j.dump()));
  const double v = j.get<double>();
  if (!std::isfinite(v)) bad(source, key, "expected a finite number");
  return v;
}

const nlohmann::json& member(const nlohmann::json& j, const char* name, const std::string& source,
                             const std::string& prefix) {
  const std::string key = prefix.empty() ? name : prefix + "." + name;
  if (!j.is_object() || !j.contains(name)) bad(source, key, "missing");
  return j.at(name);
}

Eigen::VectorXd number_array(const nlohmann::json& j, const std::string& source, const std::string& key) {
  if (!j.is_array()) bad(source, key, "expected an array of numbers");
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) {
    v[static_cast<Eigen::Index>(i)] = finite_number(j[i], source, fmt::format("{}[{}]", key, i));
  }
  return v;
}

}  // namespace

AnfisFeedforward anfis_from_json(const nlohmann::json& j, const std::string& source) {
  const nlohmann::json& schema = member(j, "schema", source, "");
  if (!schema.is_string() || schema.get<std::string>() != kSchema) {
    bad(source, "schema", fmt::format("{}: expected \"{}\"", schema.dump(), kSchema));
  }
  AnfisFeedforward model;
  const nlohmann::json& inputs = member(j, "inputs", source, "");
  if (inputs == "positions") model.inputs = AnfisInputs::positions;
  else if (inputs == "joint") model.inputs = AnfisInputs::joint;
  else bad(source, "inputs", fmt::format("{}: expected \"positions\" or \"joint\"", inputs.dump()));
  if (j.contains("memberships") && j["memberships"].is_number_integer()) model.memberships = j["memberships"].get<int>();
  if (j.contains("velocity_memberships") && j["velocity_memberships"].is_number_integer()) {
    model.velocity_memberships = j["velocity_memberships"].get<int>();
  }
  if (j.contains("cutoff_hz")) model.cutoff_hz = finite_number(j["cutoff_hz"], source, "cutoff_hz");
  if (j.contains("source") && j["source"].is_string()) model.source = j["source"].get<std::string>();
  const nlohmann::json& joints = member(j, "joints", source, "");
  if (!joints.is_array() || joints.size() != 3) bad(source, "joints", "expected an array of 3 networks (x, y, z)");
  for (int i = 0; i < 3; ++i) {
    const std::string pj = fmt::format("joints[{}]", i);
    const nlohmann::json& jn = joints[static_cast<std::size_t>(i)];
    const nlohmann::json& ins = member(jn, "inputs", source, pj);
    if (!ins.is_array() || ins.empty() || ins.size() > static_cast<std::size_t>(kAnfisMotionSignals)) {
      bad(source, pj + ".inputs", "expected an array of 1 to 9 inputs");
    }
    AnfisNetwork net;
    const int n = static_cast<int>(ins.size());
    net.offset.resize(n);
    net.scale.resize(n);
    long long rules = 1;
    for (int k = 0; k < n; ++k) {
      const std::string pk = fmt::format("{}.inputs[{}]", pj, k);
      const nlohmann::json& in = ins[static_cast<std::size_t>(k)];
      const nlohmann::json& name = member(in, "name", source, pk);
      int sig = -1;
      for (int s = 0; s < kAnfisMotionSignals; ++s) {
        if (name.is_string() && name.get<std::string>() == anfis_signal_name(s)) sig = s;
      }
      if (sig < 0) {
        bad(source, pk + ".name",
            fmt::format("{}: expected one of x, y, z, x_dot, y_dot, z_dot, x_ddot, y_ddot, z_ddot", name.dump()));
      }
      net.signal.push_back(sig);
      net.offset[k] = finite_number(member(in, "offset", source, pk), source, pk + ".offset");
      net.scale[k] = finite_number(member(in, "scale", source, pk), source, pk + ".scale");
      if (!(net.scale[k] > 0.0)) bad(source, pk + ".scale", "must be > 0");
      Eigen::VectorXd c = number_array(member(in, "centres", source, pk), source, pk + ".centres");
      Eigen::VectorXd w = number_array(member(in, "widths", source, pk), source, pk + ".widths");
      if (c.size() != w.size() || c.size() > 9) {
        bad(source, pk + ".widths", fmt::format("expected as many widths as centres ({}), at most 9", c.size()));
      }
      for (Eigen::Index m = 0; m < w.size(); ++m) {
        if (!(w[m] > 0.0)) bad(source, fmt::format("{}.widths[{}]", pk, m), "must be > 0");
      }
      if (c.size() > 0) rules *= c.size();
      if (rules > 100000) bad(source, pk + ".centres", "more than 100000 rules");
      net.centres.push_back(std::move(c));
      net.widths.push_back(std::move(w));
    }
    const nlohmann::json& cons = member(jn, "consequents", source, pj);
    if (!cons.is_array() || static_cast<long long>(cons.size()) != rules) {
      bad(source, pj + ".consequents", fmt::format("expected an array of {} rules (the product of the "
                                                   "membership counts)", rules));
    }
    net.consequents.resize(static_cast<Eigen::Index>(rules), n + 1);
    for (long long r = 0; r < rules; ++r) {
      const std::string key = fmt::format("{}.consequents[{}]", pj, r);
      const Eigen::VectorXd row = number_array(cons[static_cast<std::size_t>(r)], source, key);
      if (row.size() != n + 1) bad(source, key, fmt::format("expected {} numbers (inputs, then the constant)", n + 1));
      net.consequents.row(static_cast<Eigen::Index>(r)) = row.transpose();
    }
    if (jn.contains("training_rms") && jn["training_rms"].is_number()) model.training_rms[i] = jn["training_rms"].get<double>();
    if (jn.contains("validation_rms") && jn["validation_rms"].is_number()) model.validation_rms[i] = jn["validation_rms"].get<double>();
    model.joint[static_cast<std::size_t>(i)] = std::move(net);
  }
  return model;
}

AnfisFeedforward read_anfis_model(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw InputError(fmt::format("{}: cannot read the ANFIS model file (no such file)", path.string()));
  }
  // A regular file of sane size only: not a directory, a device or a pipe that would never end.
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(fmt::format("{}: not a regular file, expected an ANFIS model file (JSON)", path.string()));
  }
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec || size > (std::uintmax_t{64} << 20)) {
    throw InputError(fmt::format("{}: larger than 64 MiB or unreadable, expected an ANFIS model file", path.string()));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(fmt::format("{}: cannot read the ANFIS model file (unreadable)", path.string()));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: invalid JSON: {}", path.string(), e.what()));
  }
  return anfis_from_json(j, path.string());
}

}  // namespace cpmsim
