#include "cpmsim/io/overrides.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/error.hpp"
#include "overrides_toml.hpp"

namespace cpmsim {

namespace {

bool bare_key_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-';
}

// The path written back as TOML key text: bare segments as they are, others quoted.
std::string key_text(const std::vector<std::string>& path, std::size_t from = 0) {
  std::string s;
  for (std::size_t i = from; i < path.size(); ++i) {
    if (i > from) s += '.';
    bool bare = !path[i].empty();
    for (char c : path[i]) bare = bare && bare_key_char(c);
    if (bare) {
      s += path[i];
    } else {
      s += '"';
      for (char c : path[i]) {
        if (c == '"' || c == '\\') s += '\\';
        s += c;
      }
      s += '"';
    }
  }
  return s;
}

std::string toml_string_literal(const std::string& v) {
  std::string s = "\"";
  for (char c : v) {
    if (c == '"' || c == '\\') {
      s += '\\';
      s += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      s += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(c)));
    } else {
      s += c;
    }
  }
  return s + '"';
}

// "path = VALUE" parsed with the override's origin as source; VALUE that is no TOML value is
// taken as a string.
toml::table parse_assignment(const Override& o, std::size_t from) {
  const std::string lhs = key_text(o.path, from);
  try {
    toml::table t = toml::parse(lhs + " = " + o.value, o.origin);
    if (t.size() == 1) return t;
  } catch (const toml::parse_error&) {
  }
  return toml::parse(lhs + " = " + toml_string_literal(o.value), o.origin);
}

nlohmann::json to_json(const toml::node& n) {
  if (const auto* t = n.as_table()) {
    nlohmann::json j = nlohmann::json::object();
    for (auto&& [k, v] : *t) j[std::string(k.str())] = to_json(v);
    return j;
  }
  if (const auto* a = n.as_array()) {
    nlohmann::json j = nlohmann::json::array();
    for (const toml::node& e : *a) j.push_back(to_json(e));
    return j;
  }
  if (const auto* v = n.as_integer()) return v->get();
  if (const auto* v = n.as_floating_point()) {
    return std::isfinite(v->get()) ? nlohmann::json(v->get()) : nlohmann::json(fmt::format("{}", v->get()));
  }
  if (const auto* v = n.as_boolean()) return v->get();
  if (const auto* v = n.as_string()) return v->get();
  std::ostringstream os;
  n.visit([&os](const auto& x) { os << x; });
  return os.str();
}

const toml::node* at(const toml::table& root, std::initializer_list<const char*> path) {
  const toml::node* n = &root;
  for (const char* p : path) {
    if (n == nullptr || !n->is_table()) return nullptr;
    n = n->as_table()->get(p);
  }
  return n;
}

}  // namespace

std::vector<std::string> parse_key_path(std::string_view key, const std::string& what) {
  std::vector<std::string> path;
  std::size_t i = 0;
  const auto bad = [&](const std::string& why) -> InputError {
    return InputError(fmt::format("{}: key '{}' {}; expected dotted names such as robot.m4 or "
                                  "uncertainty.\"robot.m4\"",
                                  what, std::string(key), why));
  };
  if (key.empty()) throw bad("is empty");
  for (;;) {
    std::string seg;
    if (i < key.size() && key[i] == '"') {
      ++i;
      bool closed = false;
      while (i < key.size()) {
        if (key[i] == '\\' && i + 1 < key.size()) {
          seg += key[i + 1];
          i += 2;
        } else if (key[i] == '"') {
          closed = true;
          ++i;
          break;
        } else {
          seg += key[i++];
        }
      }
      if (!closed) throw bad("has an unclosed quote");
    } else {
      while (i < key.size() && bare_key_char(key[i])) seg += key[i++];
      if (seg.empty()) throw bad("has an empty or malformed part");
    }
    path.push_back(seg);
    if (i == key.size()) return path;
    if (key[i] != '.') throw bad(fmt::format("has '{}' where a '.' or the end was expected", key[i]));
    ++i;
  }
}

Override make_override(std::string_view key, std::string value, std::string origin) {
  Override o;
  o.key = std::string(key);
  o.path = parse_key_path(key, origin);
  o.value = std::move(value);
  o.origin = std::move(origin);
  if (o.value.find_first_of("\r\n") != std::string::npos) {
    throw InputError(fmt::format("{}: the value must be one line", o.origin), o.key);
  }
  return o;
}

Override parse_override(std::string_view argument, const std::string& flag) {
  const std::string origin = fmt::format("{} {}", flag, std::string(argument));
  const std::size_t eq = argument.find('=');
  if (eq == std::string_view::npos) {
    throw InputError(fmt::format("{}: expected KEY=VALUE, e.g. robot.m4=1.3", origin));
  }
  // Spaces around '=' are the shell's business, not part of the key.
  std::string_view key = argument.substr(0, eq);
  while (!key.empty() && key.back() == ' ') key.remove_suffix(1);
  std::string value(argument.substr(eq + 1));
  while (!value.empty() && value.front() == ' ') value.erase(0, 1);
  return make_override(key, std::move(value), origin);
}

std::vector<std::string> split_values(std::string_view values, const std::string& what) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const char c = values[i];
    if (quote != 0) {
      cur += c;
      if (c == '\\' && quote == '"' && i + 1 < values.size()) {
        cur += values[++i];
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') {
      if (--depth < 0) throw InputError(fmt::format("{}: unbalanced '{}'", what, c));
    }
    if (c == ',' && depth == 0) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (quote != 0 || depth != 0) {
    throw InputError(fmt::format("{}: unclosed {}", what, quote != 0 ? "quote" : "bracket"));
  }
  out.push_back(cur);
  for (const std::string& v : out) {
    if (v.find_first_not_of(' ') == std::string::npos) {
      throw InputError(fmt::format("{}: an empty value in the list", what));
    }
  }
  return out;
}

std::string toml_float(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::vector<std::string> range_values(std::string_view range, const std::string& what) {
  const std::string r(range);
  const auto fail = [&](const std::string& why) {
    return InputError(fmt::format("{}: {}; expected START:STOP:N, e.g. 0.3:2.3:5 (N values from "
                                  "START to STOP, both included)",
                                  what, why));
  };
  const std::size_t a = r.find(':');
  const std::size_t b = a == std::string::npos ? a : r.find(':', a + 1);
  if (b == std::string::npos || r.find(':', b + 1) != std::string::npos) throw fail("not three fields");
  const auto number = [&](const std::string& s, const char* name) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) {
      throw fail(fmt::format("{} '{}' is not a finite number", name, s));
    }
    return v;
  };
  const double start = number(r.substr(0, a), "START");
  const double stop = number(r.substr(a + 1, b - a - 1), "STOP");
  const std::string ns = r.substr(b + 1);
  char* end = nullptr;
  const long n = std::strtol(ns.c_str(), &end, 10);
  if (ns.empty() || end != ns.c_str() + ns.size() || n < 1 || n > 10000000) {
    throw fail(fmt::format("N '{}' is not a whole number from 1 to 10^7", ns));
  }
  if (n == 1 && start != stop) throw fail("N = 1 needs START = STOP");
  std::vector<std::string> out;
  for (long k = 0; k < n; ++k) {
    const double v = k == n - 1 ? stop
                                : start + static_cast<double>(k) * (stop - start) /
                                              static_cast<double>(n - 1);
    // 15 significant digits: 0.8, not the 0.7999999999999999 of the arithmetic.
    out.push_back(k == 0 || k == n - 1 ? toml_float(v)
                                       : toml_float(std::strtod(fmt::format("{:.15g}", v).c_str(), nullptr)));
  }
  return out;
}

nlohmann::json override_value_json(const Override& o) {
  const toml::table t = parse_assignment(o, o.path.size() - 1);
  return to_json(*t.get(o.path.back()));
}

ControllerTypeChange controller_type_change(const std::string& from, const std::string& to,
                                            const std::vector<std::string>& keys,
                                            const std::vector<std::string>& chosen, bool gains_chosen) {
  ControllerTypeChange change;
  const std::optional<ControllerType> law = controller_from_name(to);
  if (to == from || !law) return change;
  const auto in = [](const std::vector<std::string>& list, const std::string& key) {
    return std::find(list.begin(), list.end(), key) != list.end();
  };
  // The gains of the document's law are not carried over to another (they are in its units).
  if (!gains_chosen) {
    for (const std::string& key : keys) {
      if (is_controller_gain_key(key)) change.gains.push_back(key);
    }
  }
  // The document's keys the new law does not accept (another law's own settings).
  const std::vector<std::string_view>& accepted = controller_keys(*law);
  for (const std::string& key : keys) {
    if (in(change.gains, key) || in(chosen, key)) continue;
    if (std::find(accepted.begin(), accepted.end(), key) != accepted.end()) continue;
    change.others.push_back(key);
  }
  return change;
}

std::vector<std::string> controller_type_change_notes(const ControllerTypeChange& change,
                                                      const std::string& origin,
                                                      const std::string& from, const std::string& to) {
  const auto join = [](const std::vector<std::string>& keys) {
    std::string s;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      s += (i == 0 ? "controller." : i + 1 == keys.size() ? " and " : ", ") + keys[i];
    }
    return s;
  };
  std::vector<std::string> notes;
  if (!change.gains.empty()) {
    notes.push_back(fmt::format(
        "{}: the scenario's {}, gains of {} (in its units), are not carried over to {}, which "
        "takes its default gains (Table 3's for the paper's four); set them as well to choose "
        "them",
        origin, join(change.gains), from, to));
  }
  if (!change.others.empty()) {
    notes.push_back(fmt::format("{}: the scenario's {}, settings of {}, are dropped: {} does not "
                                "take them",
                                origin, join(change.others), from, to));
  }
  return notes;
}

std::vector<std::string> apply_overrides(toml::table& root, const std::vector<Override>& overrides) {
  std::vector<std::string> notes;
  // The document's law and its [controller] keys, before any override.
  const toml::node* type_node = at(root, {"controller", "type"});
  const std::string file_type = type_node != nullptr && type_node->is_string()
                                    ? type_node->as_string()->get()
                                    : std::string(controller_name(ControllerParams{}.type));
  std::vector<std::string> file_keys;
  if (const toml::node* c = root.get("controller"); c != nullptr && c->is_table()) {
    for (auto&& [k, v] : *c->as_table()) file_keys.emplace_back(k.str());
  }
  const Override* type_override = nullptr;
  bool gains_overridden = false;
  bool table_overridden = false;           // --set controller={...}: the table is the override's
  std::vector<std::string> set_keys;       // [controller] keys an override sets
  for (const Override& o : overrides) {
    toml::table* t = &root;
    std::size_t depth = 0;
    for (; depth + 1 < o.path.size(); ++depth) {
      toml::node* n = t->get(o.path[depth]);
      if (n == nullptr) break;
      if (!n->is_table()) {
        throw InputError(fmt::format("{}: {} is a value, not a table, so it has no key '{}'",
                                     o.origin,
                                     key_text(std::vector<std::string>(o.path.begin(),
                                                                       o.path.begin() + depth + 1)),
                                     o.path[depth + 1]),
                         o.key);
      }
      t = n->as_table();
    }
    toml::table parsed = parse_assignment(o, depth);
    auto it = parsed.begin();
    const toml::key k = it->first;
    it->second.visit([&](auto&& v) { t->insert_or_assign(k, std::move(v)); });
    if (o.path.size() >= 1 && o.path[0] == "controller") {
      if (o.path.size() == 1) table_overridden = true;
      if (o.path.size() == 1 || is_controller_gain_key(o.path[1])) gains_overridden = true;
      if (o.path.size() >= 2) set_keys.push_back(o.path[1]);
      if (o.path.size() == 2 && o.path[1] == "type") type_override = &o;
    }
  }
  if (type_override == nullptr || table_overridden) return notes;
  const toml::node* n = at(root, {"controller", "type"});
  const std::string new_type = n != nullptr && n->is_string() ? n->as_string()->get() : "";
  toml::node* cn = root.get("controller");
  if (cn == nullptr || !cn->is_table()) return notes;
  const ControllerTypeChange change =
      controller_type_change(file_type, new_type, file_keys, set_keys, gains_overridden);
  for (const std::string& key : change.gains) cn->as_table()->erase(key);
  for (const std::string& key : change.others) cn->as_table()->erase(key);
  for (std::string& note : controller_type_change_notes(change, type_override->origin, file_type, new_type)) {
    notes.push_back(std::move(note));
  }
  return notes;
}

}  // namespace cpmsim
