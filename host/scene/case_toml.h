// The case file's TOML access layer: values that know their dotted name ("particles[0].radius")
// and where they were written ("case.toml:12:1", or the `--set ...` text that put them there),
// so that every InputError names the key and its place; tables that reject unknown keys with
// the closest allowed one as a suggestion (Levenshtein edit distance); number ranges and how
// messages state them; the parsing of the document and of the `--set key.path=value` overrides.
// host/scene/case_file.cpp reads the sections through it, host/scene/case_particles.cpp the
// particle blocks.
#pragma once
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "host/common/errors.h"
#include "host/engine/config.h"

namespace odem::case_toml {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// Text for messages

// A number as a person writes it: "1e-7", "0.3", "inf".
std::string format_number(double x);
std::string format_vector(Vec3 v);
// A value as written in TOML, shortened for long arrays.
std::string describe(const toml::node& node);
std::string type_name(const toml::node& node);  // "an integer", "a table", ...
// "; did you mean 'x'?" when a choice is close to `word`, else " (<label>: 'a', 'b', ...)".
std::string hint(const std::string& word, const std::vector<std::string>& choices,
                 const std::string& label);

// ---------------------------------------------------------------------------------------------
// Located values

// Where messages point: "case.toml:12:1" for nodes of the case file; the `--set ...` text for
// nodes an override put there (their source path is that text).
class Source {
 public:
  explicit Source(std::string file) : file_(std::move(file)) {}
  bool from_override(const toml::source_region& r) const { return r.path && *r.path != file_; }
  std::string where(const toml::source_region& r) const {
    if (from_override(r)) return *r.path;
    if (r.begin.line == 0) return file_;
    return file_ + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column);
  }

 private:
  std::string file_;
};

// The accepted interval of a number, and how a message states it.
struct Range {
  double min = -kInf, max = kInf;
  bool min_open = false, max_open = false;
  bool allow_infinite = false;

  bool contains(double x) const {
    if (std::isnan(x) || (std::isinf(x) && !allow_infinite)) return false;
    return (min_open ? x > min : x >= min) && (max_open ? x < max : x <= max);
  }
  std::string requirement(double x) const {
    if (std::isnan(x) || (std::isinf(x) && !allow_infinite)) return "must be finite";
    if (max == kInf) return (min_open ? "must be > " : "must be >= ") + format_number(min);
    return "must be in " + std::string(min_open ? "(" : "[") + format_number(min) + ", " +
           format_number(max) + (max_open ? ")" : "]");
  }
};
inline const Range kFinite{};
inline const Range kPositive{0.0, kInf, true};
inline const Range kNonNegative{0.0};
inline const Range kPoissonRatio{0.0, 0.5, false, true};
inline const Range kRestitution{0.0, 1.0, true, false};
inline const Range kAnyOrInfinite{-kInf, kInf, false, false, true};

// A node of the case file with its dotted name ("particles[0].radius[2]") and location.
class Value {
 public:
  Value(const Source& source, const toml::node& node, std::string name, toml::source_region where)
      : source_(&source), node_(&node), name_(std::move(name)), where_(std::move(where)) {}

  const toml::node& node() const { return *node_; }
  const std::string& name() const { return name_; }
  const Source& source() const { return *source_; }

  // "<where>: <name> = <value>: <what>" (tables are not shown).
  [[noreturn]] void fail(const std::string& what) const {
    if (node_->is_table()) fail_without_value(what);
    fail_without_value(what, " = " + describe(*node_));
  }
  [[noreturn]] void fail_without_value(const std::string& what,
                                       const std::string& shown = "") const {
    const std::string subject = name_.empty() ? "" : name_ + shown + ": ";
    throw InputError(source_->where(where_) + ": " + subject + what);
  }
  [[noreturn]] void fail_type(const std::string& expected) const {
    fail_without_value("expected " + expected + ", got " + type_name(*node_));
  }

  double number(const Range& range = kFinite) const {
    double x = 0.0;
    if (const auto* f = node_->as_floating_point())
      x = f->get();
    else if (const auto* i = node_->as_integer())
      x = static_cast<double>(i->get());
    else
      fail_type("a number");
    if (!range.contains(x)) fail(range.requirement(x));
    return x;
  }
  int64_t integer(int64_t min) const {
    const auto* i = node_->as_integer();
    if (!i) fail_type("an integer");
    if (i->get() < min) fail("must be >= " + std::to_string(min));
    return i->get();
  }
  std::string string() const {
    const auto* s = node_->as_string();
    if (!s) fail_type("a string");
    return s->get();
  }
  bool boolean() const {
    const auto* b = node_->as_boolean();
    if (!b) fail_type("a boolean (true or false)");
    return b->get();
  }
  std::vector<Value> elements() const {
    const toml::array* a = node_->as_array();
    if (!a) fail_type("an array");
    std::vector<Value> items;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      items.emplace_back(*source_, e, name_ + "[" + std::to_string(i) + "]", e.source());
    }
    return items;
  }
  // An array of exactly n items; `items` names them in messages ("numbers").
  std::vector<Value> elements(std::size_t n, const std::string& items) const {
    const std::string expected = "an array of " + std::to_string(n) + " " + items;
    if (!node_->is_array()) fail_type(expected);
    std::vector<Value> e = elements();
    if (e.size() != n) fail("expected " + expected + ", got " + std::to_string(e.size()));
    return e;
  }
  std::vector<double> numbers(std::size_t n) const {
    std::vector<double> x;
    for (const Value& e : elements(n, "numbers")) x.push_back(e.number());
    return x;
  }
  Vec3 vec3() const {
    const std::vector<double> x = numbers(3);
    return {x[0], x[1], x[2]};
  }

 private:
  const Source* source_;
  const toml::node* node_;
  std::string name_;
  toml::source_region where_;
};

// A table of the case file. Construction rejects keys outside `allowed` (suggesting the closest),
// so a misspelt key is reported before the "missing key" it causes.
class Table {
 public:
  Table(const Value& value, const std::vector<std::string>& allowed) : value_(value) {
    table_ = value.node().as_table();
    if (!table_) value.fail_type("a table");
    const toml::key* first_unknown = nullptr;  // in file order (the table is sorted by key)
    for (const auto& [key, node] : *table_) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) != allowed.end()) continue;
      if (!first_unknown || key.source().begin < first_unknown->source().begin)
        first_unknown = &key;
    }
    if (!first_unknown) return;
    const std::string k(first_unknown->str());
    const toml::node& node = *table_->get(k);
    const bool is_table = node.is_table() || node.is_array_of_tables();
    member(k).fail_without_value(std::string(is_table ? "unknown table" : "unknown key") +
                                 hint(k, allowed, "allowed here"));
  }

  const std::string& name() const { return value_.name(); }
  bool has(const std::string& key) const { return table_->contains(key); }

  std::optional<Value> find(const std::string& key) const {
    if (!has(key)) return std::nullopt;
    return member(key);
  }
  Value get(const std::string& key) const {
    if (!has(key)) missing(key);
    return member(key);
  }
  [[noreturn]] void missing(const std::string& key, const std::string& note = "") const {
    fail("missing required key '" + key + "'" + note);
  }
  // "<where of the table>: <name>: <what>" (just "<file>: <what>" for the whole file).
  [[noreturn]] void fail(const std::string& what) const { value_.fail_without_value(what); }
  // A key that does not apply in this table's variant (a plane wall's `radius`).
  void forbid(const std::string& key, const std::string& why) const {
    if (has(key)) member(key).fail(why);
  }

  double number_or(const std::string& key, double fallback, const Range& range) const {
    const auto v = find(key);
    return v ? v->number(range) : fallback;
  }
  std::string string_or(const std::string& key, const std::string& fallback) const {
    const auto v = find(key);
    return v ? v->string() : fallback;
  }

  Table table(const std::string& key, const std::vector<std::string>& allowed) const {
    if (!has(key)) fail("missing required table [" + key + "]");
    return Table(member(key), allowed);
  }
  std::optional<Table> optional_table(const std::string& key,
                                      const std::vector<std::string>& allowed) const {
    if (!has(key)) return std::nullopt;
    return Table(member(key), allowed);
  }
  // The tables of [[key]] (none when absent).
  std::vector<Table> tables(const std::string& key, const std::vector<std::string>& allowed) const {
    std::vector<Table> out;
    const auto v = find(key);
    if (!v) return out;
    if (!v->node().is_array()) v->fail_type("an array of tables [[" + key + "]]");
    for (const Value& e : v->elements()) out.emplace_back(e, allowed);
    return out;
  }

 private:
  // A member names the key's position, or the --set text when an override replaced the value.
  Value member(const std::string& key) const {
    const auto it = table_->find(key);
    const toml::source_region& where = value_.source().from_override(it->second.source())
                                           ? it->second.source()
                                           : it->first.source();
    const std::string dotted = name().empty() ? key : name() + "." + key;
    return Value(value_.source(), it->second, dotted, where);
  }

  Value value_;
  const toml::table* table_;
};
// ---------------------------------------------------------------------------------------------
// Values the sections share

// `path` relative to `base_dir` (left as it is when absolute or base_dir is empty), normalised.
std::string resolve_path(const std::filesystem::path& base_dir, const std::string& path);
// The index of v's string in `options` (a message with a suggestion when it is none of them).
std::size_t choice(const Value& v, const std::vector<std::string>& options);
// The index of the material v names.
int material_reference(const Value& v, const SimulationConfig& config);
// The keys `min` and `max` of a box, max > min in every component (`min_label` for messages).
void read_box(const Table& t, const std::string& min_label, Vec3& lo, Vec3& hi);

// ---------------------------------------------------------------------------------------------
// Parsing and --set overrides

// The document, or its syntax error. toml++ throws its errors, except in a compiler pass without
// exceptions (the device pass of an nvptx build compiles this host code too), where it returns
// them; this is the one place that depends on which.
std::variant<toml::table, toml::parse_error> parse_toml(const std::string& text,
                                                        const std::string& source_path);

// Applies "dotted.path=value". The value is TOML; the key may be new if its parent exists.
// Setting simulation.steps drops simulation.end_time and vice versa (they are alternatives).
void apply_override(toml::table& root, const std::string& assignment);

}  // namespace odem::case_toml
