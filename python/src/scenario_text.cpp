#include "scenario_text.hpp"

#include <cstddef>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "cpmsim/error.hpp"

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

}  // namespace

std::string set_scenario_key(const std::string& text, const std::string& source,
                             const std::string& key, const std::string& literal) {
  std::vector<std::string> parts;
  for (std::size_t from = 0;;) {
    const std::size_t dot = key.find('.', from);
    parts.push_back(key.substr(from, dot == std::string::npos ? std::string::npos : dot - from));
    if (dot == std::string::npos) break;
    from = dot + 1;
  }
  for (const std::string& p : parts) {
    if (!bare_key(p)) {
      throw InputError(fmt::format("{}: set('{}'): expected a dotted key of letters, digits, _ and - "
                                   "such as robot.m4",
                                   source, key),
                       key);
    }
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
      std::string prefix;
      for (std::size_t i = 0; i <= depth; ++i) prefix += (i > 0 ? "." : "") + parts[i];
      throw InputError(fmt::format("{}: set('{}'): {} is not a table", source, key, prefix), key);
    }
    table = n->as_table();
  }
  const std::string line = fmt::format("{} = {}\n", parts.back(), literal);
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
    // A table of its own header: the key goes on the line after the header.
    const std::size_t header = offset_of(text, table->source().begin);
    const std::size_t at = after_line(text, header);
    std::string head = text.substr(0, at);
    if (!head.empty() && head.back() != '\n') head += '\n';
    return head + line + text.substr(at);
  }
  // The table (or a parent of it) is missing: a new one at the end.
  std::string name;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) name += (i > 0 ? "." : "") + parts[i];
  std::string out = text;
  if (!out.empty() && out.back() != '\n') out += '\n';
  return out + "[" + name + "]\n" + line;
}

}  // namespace cpmsim::python
