#include "scenario_text.hpp"

#include <cstddef>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/overrides.hpp"

namespace cpmsim::python {

namespace {

// Byte offset of a toml++ position (1-based line, 1-based column in code points) in text.
std::size_t offset_of(const std::string& text, const toml::source_position& p) {
  std::size_t off = 0;
  for (toml::source_index line = 1; line < p.line && off < text.size(); ++off) {
    if (text[off] == '\n') ++line;
  }
  for (toml::source_index col = 1; col < p.column && off < text.size(); ++col) {
    ++off;  // past the lead byte, then past continuation bytes of the code point
    while (off < text.size() && (static_cast<unsigned char>(text[off]) & 0xC0) == 0x80) ++off;
  }
  return off;
}

// Offset just after the end of the line holding `off` (after its '\n', or the text's end).
std::size_t after_line(const std::string& text, std::size_t off) {
  const std::size_t nl = text.find('\n', off);
  return nl == std::string::npos ? text.size() : nl + 1;
}

bool bare_key(const std::string& part) {
  if (part.empty()) return false;
  for (char c : part) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

// A key segment as TOML writes it: bare when it can be, else a quoted string.
std::string key_segment(const std::string& part) {
  if (bare_key(part)) return part;
  std::string out = "\"";
  for (const char c : part) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string dotted(const std::vector<std::string>& parts, std::size_t count) {
  std::string name;
  for (std::size_t i = 0; i < count; ++i) name += (i > 0 ? "." : "") + key_segment(parts[i]);
  return name;
}

// Whether the table at `parts[0..count)` has a header of its own ([a.b]) at `begin`: a table
// created implicitly by a sub-table's header ([a.b.c]) or by dotted keys (b.c = 1) has its
// source there instead.
bool own_header(const std::string& text, std::size_t begin, const std::vector<std::string>& parts,
                std::size_t count) {
  if (begin >= text.size() || text[begin] != '[' || (begin + 1 < text.size() && text[begin + 1] == '[')) {
    return false;
  }
  const std::size_t close = text.find(']', begin);
  if (close == std::string::npos) return false;
  std::string inside = text.substr(begin + 1, close - begin - 1);
  std::string compact;
  char quote = 0;
  for (const char c : inside) {  // spaces around the dots are allowed in a header
    if (quote == 0 && (c == ' ' || c == '\t')) continue;
    if (quote == 0 && (c == '"' || c == '\'')) quote = c;
    else if (quote != 0 && c == quote) quote = 0;
    compact += c;
  }
  try {
    const std::vector<std::string> header = parse_key_path(compact, "header");
    return header == std::vector<std::string>(parts.begin(), parts.begin() + static_cast<std::ptrdiff_t>(count));
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace

std::string set_scenario_key(const std::string& text, const std::string& source,
                             const std::string& key, const std::string& literal) {
  std::vector<std::string> parts;
  try {
    parts = parse_key_path(key, "set");
  } catch (const InputError&) {
    throw InputError(fmt::format("{}: set('{}'): expected a dotted key such as robot.m4 or "
                                 "uncertainty.\"robot.m4\"",
                                 source, key),
                     key);
  }
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: {}", source, e.description()), key);
  }
  const toml::table* table = &root;
  std::size_t depth = 0;
  for (; depth + 1 < parts.size(); ++depth) {
    const toml::node* n = table->get(parts[depth]);
    if (n == nullptr) break;
    if (!n->is_table()) {
      const std::string prefix = dotted(parts, depth + 1);
      throw InputError(fmt::format("{}: set('{}'): {} is not a table", source, key, prefix), key);
    }
    table = n->as_table();
  }
  const std::string line = fmt::format("{} = {}\n", key_segment(parts.back()), literal);
  if (depth + 1 == parts.size()) {
    if (const toml::node* n = table->get(parts.back())) {
      // Replace the value where it stands.
      const std::size_t begin = offset_of(text, n->source().begin);
      const std::size_t end = offset_of(text, n->source().end);
      return text.substr(0, begin) + literal + text.substr(end);
    }
    if (table->is_inline()) {
      throw InputError(fmt::format("{}: set('{}'): the table is an inline table; add the key to the "
                                   "text instead",
                                   source, key),
                       key);
    }
    if (table == &root) return line + text;
    const std::size_t header = offset_of(text, table->source().begin);
    if (!own_header(text, header, parts, depth)) {
      // A table without a header of its own ([plant] made by [plant.friction]): its header at
      // the end (TOML allows a table after its sub-tables).
      std::string out = text;
      if (!out.empty() && out.back() != '\n') out += '\n';
      return out + "[" + dotted(parts, depth) + "]\n" + line;
    }
    // A table of its own header: the key goes on the line after the header.
    const std::size_t at = after_line(text, header);
    std::string head = text.substr(0, at);
    if (!head.empty() && head.back() != '\n') head += '\n';
    return head + line + text.substr(at);
  }
  // The table (or a parent of it) is missing: a new one at the end.
  const std::string name = dotted(parts, parts.size() - 1);
  std::string out = text;
  if (!out.empty() && out.back() != '\n') out += '\n';
  return out + "[" + name + "]\n" + line;
}

namespace {

toml::table parse_text(const std::string& text, const std::string& source, const std::string& key) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: {}", source, e.description()), key);
  }
}

// The law [controller] type names in a document (the reader's default when it names none) and
// the table's keys.
std::string law_of(const toml::table& root, std::vector<std::string>* keys) {
  std::string law = controller_name(ControllerParams{}.type);
  if (const toml::table* c = root["controller"].as_table()) {
    if (const auto* t = c->get_as<std::string>("type")) law = t->get();
    if (keys != nullptr) {
      for (auto&& [k, v] : *c) keys->emplace_back(k.str());
    }
  }
  return law;
}

}  // namespace

std::string drop_for_type_change(const std::string& text, const std::string& changed,
                                 const std::string& source, std::vector<std::string>& notes) {
  const std::string key = "controller.type";
  std::vector<std::string> keys;
  const std::string from = law_of(parse_text(text, source, key), &keys);
  const std::string to = law_of(parse_text(changed, source, key), nullptr);
  const ControllerTypeChange change = controller_type_change(from, to, keys, {"type"}, false);
  std::string out = changed;
  std::vector<std::string> drop = change.gains;
  drop.insert(drop.end(), change.others.begin(), change.others.end());
  for (const std::string& k : drop) {
    const toml::table root = parse_text(out, source, key);
    const toml::table* c = root["controller"].as_table();
    if (c == nullptr) break;
    if (c->is_inline()) {
      throw InputError(fmt::format("{}: set('controller.type', '{}'): controller.{} is in an inline "
                                   "table and must go with the old law; write [controller] as a "
                                   "section, or set the law's gains in the text",
                                   source, to, k),
                       key);
    }
    const auto it = c->find(k);
    if (it == c->end()) continue;
    // From the start of the key's line to the end of the line where its value ends.
    std::size_t begin = offset_of(out, it->first.source().begin);
    while (begin > 0 && out[begin - 1] != '\n') --begin;
    const std::size_t end = after_line(out, offset_of(out, it->second.source().end));
    out = out.substr(0, begin) + out.substr(end);
  }
  notes = controller_type_change_notes(change, fmt::format("set('controller.type', '{}')", to), from, to);
  return out;
}

}  // namespace cpmsim::python
