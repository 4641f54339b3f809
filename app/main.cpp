// cpmsim: command-line front end of the library. Exit codes: 0 done, 2 bad input (usage, file,
// value), 3 a simulation ended on a safety status. Messages go to stderr.

#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "cpmsim/error.hpp"

int main(int argc, char** argv) {
  using namespace cpmsim::cli;
  CLI::App app{"cpmsim: model, control and simulation of the 3-PRRR Cartesian Parallel "
               "Manipulator (Kim & Tsai; Elkady et al.)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "cpmsim 0.1.0");

  Table3Args t3;
  CLI::App* table3 = app.add_subcommand(
      "table3", "The paper's experiment (Section 5): the four controllers with Table 3's gains on "
                "the circle, compared with the paper's RSMEs");
  table3->add_option("--json", t3.json, "Write the rows as JSON to FILE");
  table3->add_option("--csv-dir", t3.csv_dir,
                     "Write one trace per controller to DIR/<controller>.csv (DIR is created)");
  table3->add_option("--dt", t3.dt, "RK4 step [s]")->capture_default_str();
  table3->add_option("--sample-rate", t3.sample_rate, "Trace and metric sample rate [Hz]")
      ->capture_default_str();

  SimulateArgs sim;
  CLI::App* simulate = app.add_subcommand("simulate", "Run one scenario file (TOML)");
  simulate->add_option("scenario", sim.scenario, "Scenario file (TOML)")->required();
  simulate->add_option("--json", sim.json, "Write scenario as understood, status and metrics");
  simulate->add_option("--csv", sim.csv, "Write the sampled trace");

  InverseDynamicsArgs id;
  CLI::App* inverse = app.add_subcommand(
      "inverse-dynamics", "Actuator forces the scenario's trajectory needs (the paper's Fig. 10)");
  inverse->add_option("scenario", id.scenario, "Scenario file (TOML)")->required();
  inverse->add_option("--csv", id.csv, "Write t, F_x, F_y, F_z, M_xx, M_yy, M_zz, K_x, K_y, K_z");

  KinematicsArgs kin;
  CLI::App* kinematics = app.add_subcommand(
      "kinematics", "Inverse kinematics at one platform position: passive angles, joints, "
                    "singularity measure");
  kinematics->add_option("X", kin.x, "Platform x [m]")->required();
  kinematics->add_option("Y", kin.y, "Platform y [m]")->required();
  kinematics->add_option("Z", kin.z, "Platform z [m]")->required();
  kinematics->add_option("--posture", kin.posture, "Elbow signs of limbs 1-3, e.g. 1 -1 -1")
      ->expected(3);
  kinematics->add_option("--scenario", kin.scenario, "Take the robot from this scenario file");
  kinematics->add_option("--json", kin.json, "Write the result as JSON to FILE");

  if (argc >= 2 && argv[1][0] != '-') {
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) known = known || sub->check_name(argv[1]);
    if (!known) {
      std::cerr << "cpmsim: error: unknown command '" << argv[1]
                << "'; expected one of: table3, simulate, inverse-dynamics, kinematics (see "
                   "--help)\n";
      return kBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kBadInput;
  }
  try {
    if (*table3) return run_table3(t3);
    if (*simulate) return run_simulate(sim);
    if (*inverse) return run_inverse_dynamics(id);
    if (*kinematics) return run_kinematics(kin);
  } catch (const cpmsim::InputError& e) {
    std::cerr << "cpmsim: error: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "cpmsim: internal error: " << e.what() << "\n";
    return 1;
  }
  return kBadInput;
}
