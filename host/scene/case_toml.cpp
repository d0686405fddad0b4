// The case file's TOML access layer: see host/scene/case_toml.h.
#include "host/scene/case_toml.h"

#include <charconv>
#include <cstdio>
#include <sstream>

namespace odem::case_toml {

namespace fs = std::filesystem;


// A number as a person writes it: "1e-7", "0.3", "inf".
std::string format_number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.15g", x);
  std::string s = buffer;
  const std::size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::size_t digit = e + 1;
  if (s[digit] == '+')
    s.erase(digit, 1);
  else
    ++digit;  // keep the '-'
  while (digit + 1 < s.size() && s[digit] == '0') s.erase(digit, 1);
  return s;
}

std::string format_vector(Vec3 v) {
  return "(" + format_number(v.x) + ", " + format_number(v.y) + ", " + format_number(v.z) + ")";
}

// A value as written in TOML, shortened for long arrays.
std::string describe(const toml::node& node) {
  if (const auto* v = node.as_floating_point()) return format_number(v->get());
  if (const auto* v = node.as_integer()) return std::to_string(v->get());
  if (const auto* v = node.as_string()) return "\"" + v->get() + "\"";
  if (const auto* v = node.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* a = node.as_array()) {
    constexpr std::size_t kShown = 4;
    std::string s = "[";
    for (std::size_t i = 0; i < a->size() && i < kShown; ++i)
      s += (i ? ", " : "") + describe(*a->get(i));
    return s + (a->size() > kShown ? ", ...]" : "]");
  }
  if (node.is_table()) return "{...}";
  std::ostringstream s;  // dates and times
  node.visit([&](const auto& v) { s << v; });
  return s.str();
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

std::string quoted_list(const std::vector<std::string>& words) {
  std::string s;
  for (const std::string& w : words) s += (s.empty() ? "'" : ", '") + w + "'";
  return s;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitute = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      diagonal = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, substitute});
    }
  }
  return row[b.size()];
}

// "; did you mean 'x'?" when a choice is close to `word`, else " (<label>: 'a', 'b', ...)".
std::string hint(const std::string& word, const std::vector<std::string>& choices,
                 const std::string& label) {
  const std::string* best = nullptr;
  std::size_t best_distance = 0;
  for (const std::string& c : choices) {
    const std::size_t d = edit_distance(word, c);
    if (!best || d < best_distance) best = &c, best_distance = d;
  }
  if (best && best_distance <= std::max<std::size_t>(2, best->size() / 3))
    return "; did you mean '" + *best + "'?";
  return " (" + label + ": " + quoted_list(choices) + ")";
}

std::string resolve_path(const fs::path& base_dir, const std::string& path) {
  const fs::path p(path);
  if (p.is_absolute() || base_dir.empty()) return p.lexically_normal().string();
  return (base_dir / p).lexically_normal().string();
}

std::size_t choice(const Value& v, const std::vector<std::string>& options) {
  const std::string s = v.string();
  const auto it = std::find(options.begin(), options.end(), s);
  if (it == options.end()) v.fail("unknown value" + hint(s, options, "expected one of"));
  return static_cast<std::size_t>(it - options.begin());
}

int material_reference(const Value& v, const SimulationConfig& config) {
  const std::string name = v.string();
  const int index = config.material_index(name);
  if (index >= 0) return index;
  std::vector<std::string> names;
  for (const Material& m : config.materials) names.push_back(m.name);
  v.fail("unknown material" + hint(name, names, "defined materials"));
}

void read_box(const Table& t, const std::string& min_label, Vec3& lo, Vec3& hi) {
  lo = t.get("min").vec3();
  const Value max = t.get("max");
  hi = max.vec3();
  if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z))
    max.fail("must be greater than " + min_label + " = " + format_vector(lo) +
             " in every component");
}

// ---------------------------------------------------------------------------------------------
// Parsing and --set overrides

// The document, or its syntax error. toml++ throws its errors, except in a compiler pass without
// exceptions (the device pass of an nvptx build compiles this host code too), where it returns
// them; this is the one place that depends on which.
std::variant<toml::table, toml::parse_error> parse_toml(const std::string& text,
                                                        const std::string& source_path) {
#if TOML_EXCEPTIONS
  try {
    return toml::parse(std::string_view(text), std::string_view(source_path));
  } catch (const toml::parse_error& e) {
    return e;
  }
#else
  toml::parse_result result = toml::parse(std::string_view(text), std::string_view(source_path));
  if (!result) return std::move(result).error();
  return std::move(result).table();
#endif
}

bool parse_index(const std::string& s, std::size_t& index) {
  const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), index);
  return error == std::errc() && end == s.data() + s.size();
}

// The member `key` of a table, or element `key` (a number) of an array; null when absent.
toml::node* child(toml::node& parent, const std::string& key) {
  if (toml::table* t = parent.as_table()) return t->get(key);
  std::size_t index = 0;
  if (toml::array* a = parent.as_array(); a && parse_index(key, index)) return a->get(index);
  return nullptr;
}

// Applies "dotted.path=value". The value is TOML; the key may be new if its parent exists.
// Setting simulation.steps drops simulation.end_time and vice versa (they are alternatives).
void apply_override(toml::table& root, const std::string& assignment) {
  const std::string origin = "--set " + assignment;
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos) throw InputError(origin + ": expected key.path=value");

  std::string path = assignment.substr(0, eq);
  path.erase(path.find_last_not_of(" \t") + 1);
  path.erase(0, path.find_first_not_of(" \t"));
  std::vector<std::string> keys;
  std::istringstream path_stream(path);
  for (std::string k; std::getline(path_stream, k, '.');) keys.push_back(k);
  if (keys.empty() || path.back() == '.' ||
      std::any_of(keys.begin(), keys.end(), [](const std::string& k) { return k.empty(); }))
    throw InputError(origin + ": malformed key path '" + path + "'");

  const std::string text = assignment.substr(eq + 1);
  auto parsed = parse_toml("value = " + text, origin);
  if (const auto* e = std::get_if<toml::parse_error>(&parsed))
    throw InputError(origin + ": malformed value '" + text + "': " + std::string(e->description()) +
                     " (the value is TOML: strings need quotes, --set 'output.dir=\"runs/a\"')");
  toml::table& assigned = std::get<toml::table>(parsed);
  if (assigned.size() != 1) throw InputError(origin + ": malformed value '" + text + "'");
  toml::node& value = *assigned.get("value");

  toml::node* parent = &root;
  std::string walked;
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    walked += (i ? "." : "") + keys[i];
    parent = child(*parent, keys[i]);
    if (!parent) throw InputError(origin + ": '" + walked + "' does not exist in the case file");
  }
  const std::string& last = keys.back();
  std::size_t index = 0;
  if (toml::table* t = parent->as_table()) {
    if (keys.size() == 2 && keys[0] == "simulation" && last == "steps") t->erase("end_time");
    if (keys.size() == 2 && keys[0] == "simulation" && last == "end_time") t->erase("steps");
    value.visit([&](auto& v) { t->insert_or_assign(last, std::move(v)); });
  } else if (toml::array* a = parent->as_array();
             a && parse_index(last, index) && index < a->size()) {
    value.visit([&](auto& v) { a->replace(a->cbegin() + index, std::move(v)); });
  } else {
    throw InputError(origin + ": '" + path + "' does not exist in the case file");
  }
}

}  // namespace odem::case_toml
