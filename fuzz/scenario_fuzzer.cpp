// libFuzzer target over the scenario parser and its validation (cpmsim::parse_scenario).
//
// Expected outcomes: a scenario, or a cpmsim::InputError whose message starts with the source
// name. Findings (the input is saved as crash-*, leak-*, timeout-* or oom-*):
//   - any other exception, a crash, or a report of AddressSanitizer, LeakSanitizer or
//     UndefinedBehaviorSanitizer (all fatal in this build);
//   - parse_scenario slower than the budget, 100 ms in a Release build. This build is instrumented
//     (ASan, UBSan, coverage) and some 20-50 times slower, so the budget is relative: 25 times the
//     paper's scenario (the empty document, 40002 trajectory points), timed at start-up, which
//     takes about 2-4 ms in a Release build. The worst plans the limits allow evaluate 200002
//     points (test/sim/robustness_test.cpp counts them; BM_ValidateScenario times them against
//     the paper's: about 10 times in a Release build, 5-6 times in this one).
//     CPMSIM_FUZZ_BUDGET_MS=N sets an absolute budget instead. A slow input is timed twice and the
//     faster run counts, so that one preempted run is not a finding;
//   - for an accepted scenario, a broken promise of the validation: its run plan fails or
//     exceeds the documented limits (1e7 samples, 4e9 RK4 steps), or the scenario as understood
//     (scenario_to_json), written back as TOML, does not parse to the same scenario.
// Skipped: inputs holding a code point for which toml++ 3.3.0 (Debian 12) reaches
// __builtin_unreachable in is_non_ascii_horizontal_whitespace, a known upstream bug
// (marzer/tomlplusplus #190, #295; fixed by PR #305) that cpmsim cannot fix: U+00A1-U+0499,
// U+2C5E-U+3057 except U+3000, U+FB26-U+FEFE (only outside comments and strings do they reach
// the bug; the harness skips them anywhere). Debian's Release library, built by gcc, reports
// them as parse errors; see docs/testing.md, "Fuzzing".
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>
#include <string_view>
#include <typeinfo>

#include <nlohmann/json.hpp>

#include "cpmsim/error.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace {

constexpr const char* kSource = "fuzz.toml";
constexpr double kBudgetInPaperScenarios = 25.0;
double g_budget_ms = 0.0;

[[noreturn]] void finding(const std::string& what, std::string_view input) {
  std::fprintf(stderr, "\n==== scenario_fuzzer finding: %s\n---- input (%zu bytes):\n%.*s\n----\n",
               what.c_str(), input.size(), static_cast<int>(input.size()), input.data());
  std::abort();
}

// parse_scenario, with every outcome other than a scenario or an InputError naming the source
// turned into a finding. Returns true and fills `out` when the scenario was accepted.
bool parse(std::string_view text, std::string_view input, cpmsim::Scenario& out) {
  try {
    out = cpmsim::parse_scenario(text, kSource);
    return true;
  } catch (const cpmsim::InputError& e) {
    const std::string_view msg = e.what();
    if (msg.substr(0, std::string_view(kSource).size()) != kSource) {
      finding("InputError message does not start with the source name: " + std::string(msg),
              input);
    }
    return false;
  } catch (const std::exception& e) {
    finding(std::string("exception other than InputError: ") + typeid(e).name() + ": " + e.what(),
            input);
  } catch (...) {
    finding("exception not derived from std::exception", input);
  }
}

// One table of the scenario JSON and its sub-tables ([plant.friction], [uncertainty."robot.m4"])
// as TOML; keys quoted (JSON's string escapes are TOML's basic string's).
void table_to_toml(const std::string& header, const nlohmann::json& table, std::ostringstream& os) {
  os << "[" << header << "]\n";
  for (const auto& [key, value] : table.items()) {
    if (value.is_object()) continue;
    // An unlimited actuator force is written as the string "inf" in JSON, inf in TOML.
    os << nlohmann::json(key).dump() << " = "
       << (value == "inf" ? std::string("inf") : value.dump()) << "\n";
  }
  for (const auto& [key, value] : table.items()) {
    if (value.is_object()) table_to_toml(header + "." + nlohmann::json(key).dump(), value, os);
  }
}

// The scenario JSON (scenario_to_json's layout is the TOML file's) written back as TOML.
std::string json_to_toml(const nlohmann::json& j) {
  std::ostringstream os;
  for (const auto& [section, table] : j.items()) {
    if (!table.is_object()) continue;  // "source"
    table_to_toml(nlohmann::json(section).dump(), table, os);
  }
  return os.str();
}

void check_accepted(const cpmsim::Scenario& sc, std::string_view input) {
  cpmsim::SimulationPlan plan;
  try {
    plan = cpmsim::plan_simulation(sc.simulation, sc.trajectory.duration());
  } catch (const std::exception& e) {
    finding(std::string("accepted scenario, but plan_simulation throws: ") + e.what(), input);
  }
  if (plan.total_steps < 1 || plan.total_steps > 4'000'000'000 || plan.samples < 2 ||
      plan.samples > 10'000'000 || plan.steps_per_sample < 1 ||
      plan.total_steps % plan.steps_per_sample != 0 ||
      static_cast<std::int64_t>(plan.samples) != plan.total_steps / plan.steps_per_sample + 1) {
    finding("accepted scenario with a plan outside the limits: total_steps = " +
                std::to_string(plan.total_steps) + ", steps_per_sample = " +
                std::to_string(plan.steps_per_sample) + ", samples = " +
                std::to_string(plan.samples),
            input);
  }
  // [uncertainty] is left out of the round trip: its draws are checked against the file's own
  // keys (a drawn plant.friction.coulomb with breakaway unset moves breakaway with it), and the
  // echo writes every key explicitly.
  nlohmann::json j1 = cpmsim::scenario_to_json(sc);
  j1.erase("uncertainty");
  const std::string toml = json_to_toml(j1);
  cpmsim::Scenario again;
  if (!parse(toml, input, again)) {
    finding("the accepted scenario, written back as TOML, is rejected:\n" + toml, input);
  }
  nlohmann::json j2 = cpmsim::scenario_to_json(again);
  j2.erase("uncertainty");
  if (j1 != j2) {
    finding("written back as TOML, the scenario parses differently:\n" + j1.dump(1) + "\n" +
                j2.dump(1),
            input);
  }
}

// True when text holds a well-formed UTF-8 sequence for a code point of the known toml++ bug.
bool has_toml_unreachable_code_point(std::string_view text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto b = static_cast<unsigned char>(text[i]);
    std::size_t n = 0;
    char32_t c = 0;
    if ((b & 0xE0) == 0xC0) {
      n = 1;
      c = b & 0x1F;
    } else if ((b & 0xF0) == 0xE0) {
      n = 2;
      c = b & 0x0F;
    } else {
      continue;  // ASCII, a continuation byte, or a 4-byte sequence (above U+FFFF)
    }
    if (i + n >= text.size()) continue;
    bool ok = true;
    for (std::size_t k = 1; k <= n; ++k) {
      const auto cb = static_cast<unsigned char>(text[i + k]);
      ok = ok && (cb & 0xC0) == 0x80;
      c = (c << 6) | (cb & 0x3F);
    }
    if (!ok) continue;
    if ((c >= 0xA1 && c <= 0x499) || (c >= 0x2C5E && c <= 0x3057 && c != 0x3000) ||
        (c >= 0xFB26 && c <= 0xFEFE)) {
      return true;
    }
  }
  return false;
}

double parse_ms(std::string_view text, bool& accepted, cpmsim::Scenario& sc) {
  const auto t0 = std::chrono::steady_clock::now();
  accepted = parse(text, text, sc);
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  if (const char* b = std::getenv("CPMSIM_FUZZ_BUDGET_MS")) {
    g_budget_ms = std::atof(b);
    std::fprintf(stderr, "scenario_fuzzer: budget %.1f ms an input (CPMSIM_FUZZ_BUDGET_MS)\n",
                 g_budget_ms);
    return 0;
  }
  bool accepted = false;
  cpmsim::Scenario sc;
  double paper_ms = 1e300;
  for (int i = 0; i < 5; ++i) paper_ms = std::min(paper_ms, parse_ms("", accepted, sc));
  if (!accepted) finding("the paper's scenario (the empty document) is rejected", "");
  g_budget_ms = kBudgetInPaperScenarios * paper_ms;
  std::fprintf(stderr,
               "scenario_fuzzer: the paper's scenario takes %.1f ms in this build; budget %.0f ms "
               "an input (%.0f times that, about 100 ms in a Release build)\n",
               paper_ms, g_budget_ms, kBudgetInPaperScenarios);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (has_toml_unreachable_code_point(text)) return -1;  // not added to the corpus
  bool accepted = false;
  cpmsim::Scenario sc;
  double ms = parse_ms(text, accepted, sc);
  if (g_budget_ms > 0.0 && ms > g_budget_ms) {
    ms = std::min(ms, parse_ms(text, accepted, sc));
    if (ms > g_budget_ms) {
      finding("slow input: parse_scenario took " + std::to_string(ms) + " ms, budget " +
                  std::to_string(g_budget_ms) + " ms (CPMSIM_FUZZ_BUDGET_MS)",
              text);
    }
  }
  if (accepted) check_accepted(sc, text);
  return 0;
}
