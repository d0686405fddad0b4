#include "host/scene/case_file.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <variant>

#include "kernels/core/particle_flags.h"
#include "host/scene/agglomerate.h"
#include "host/common/errors.h"
#include "host/scene/grain_generator.h"
#include "host/io/particle_file.h"

namespace odem {
namespace {

namespace fs = std::filesystem;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Step numbers stay exact in a double (t = step dt) and far from overflowing a long.
constexpr int64_t kMaxSteps = int64_t{1} << 53;
// The kernels index particles with an int.
constexpr int64_t kMaxParticles = std::numeric_limits<int>::max();

// ---------------------------------------------------------------------------------------------
// Text for messages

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
const Range kFinite{};
const Range kPositive{0.0, kInf, true};
const Range kNonNegative{0.0};
const Range kPoissonRatio{0.0, 0.5, false, true};
const Range kRestitution{0.0, 1.0, true, false};
const Range kAnyOrInfinite{-kInf, kInf, false, false, true};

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
// Reading the sections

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

void read_simulation(const Table& root, SimulationConfig& config) {
  const Table sim =
      root.table("simulation", {"dt", "end_time", "steps", "gravity", "skin", "contact_pool", "strict",
                                "stop_kinetic_energy", "stop_after", "max_overlap",
                                "max_start_overlap",
                                "guard_every", "max_energy_growth", "outside_domain"});
  config.dt = sim.get("dt").number(kPositive);
  const auto end_time = sim.find("end_time");
  const auto steps = sim.find("steps");
  if (end_time && steps) steps->fail("give either end_time or steps, not both");
  if (!end_time && !steps) sim.fail("missing 'end_time' or 'steps' (give exactly one)");
  if (end_time) config.end_time = end_time->number(kPositive);
  if (steps) config.steps = steps->integer(1);
  if (steps && config.steps > kMaxSteps) steps->fail("must be at most 2^53");
  if (end_time && !(config.end_time / config.dt <= kMaxSteps))
    end_time->fail("is " + format_number(config.end_time / config.dt) + " steps of dt = " +
                   format_number(config.dt) + "; at most 2^53");
  if (const auto g = sim.find("gravity")) config.gravity = g->vec3();
  config.skin = sim.number_or("skin", 0.0, kNonNegative);
  config.contact_pool = sim.number_or("contact_pool", config.contact_pool, kNonNegative);
  if (const auto s = sim.find("strict")) config.strict = s->boolean();
  config.stop_kinetic_energy = sim.number_or("stop_kinetic_energy", 0.0, kNonNegative);
  config.stop_after = sim.number_or("stop_after", 0.0, kNonNegative);
  config.max_overlap = sim.number_or("max_overlap", config.max_overlap, kPositive);
  config.max_start_overlap =
      sim.number_or("max_start_overlap", config.max_start_overlap, kPositive);
  if (const auto every = sim.find("guard_every")) config.guard_every = every->integer(1);
  config.max_energy_growth =
      sim.number_or("max_energy_growth", config.max_energy_growth, kNonNegative);
  if (const auto o = sim.find("outside_domain"))
    config.outside_domain = choice(*o, {"stop", "delete"}) == 0 ? OutsideDomain::stop
                                                                : OutsideDomain::remove;
}

// [prepare]: the bed this case starts from; it is made (and cached) before the particles are read.
const std::vector<std::string> kAnalysisKeys = {"crater",   "figures",          "center",
                                                "surface_z", "container_radius", "bottom_height"};

// The packing region of the crater analysis must lie inside the bed, below the cut of a prepared
// bed: checked before the bed is prepared (which can take minutes).
void check_packing_region(const Table& root, double cut) {
  const auto a = root.optional_table("analysis", kAnalysisKeys);
  if (!a || !std::isfinite(cut)) return;
  const auto crater = a->find("crater");
  if (!crater || !crater->boolean()) return;
  const double height = a->number_or("bottom_height", AnalysisSpec{}.bottom_height, kPositive);
  if (height < cut) return;
  std::ostringstream m;
  m << "must be below the bed's surface, prepare.cut_height = " << cut
    << " m (the packing fraction of the bottom of the bed; the paper's 20 mm is 0.26 of its bed)";
  if (a->find("bottom_height")) a->get("bottom_height").fail(m.str());
  std::ostringstream d;
  d << "bottom_height = " << height << " m (the default) " << m.str() << ": set analysis.bottom_height";
  a->fail(d.str());
}

void read_prepare(const Table& root, const fs::path& base_dir, const BedPreparer& prepare_bed,
                  SimulationConfig& config) {
  const auto prep = root.optional_table("prepare", {"bed_case", "bed_file", "cut_height"});
  if (!prep) return;
  PrepareSpec& p = config.prepare;
  p.bed_case = resolve_path(base_dir, prep->get("bed_case").string());
  if (!fs::is_regular_file(p.bed_case)) prep->get("bed_case").fail("file not found: " + p.bed_case);
  p.bed_file = resolve_path(base_dir, prep->get("bed_file").string());
  p.cut_height = prep->number_or("cut_height", p.cut_height, kFinite);
  check_packing_region(root, p.cut_height);
  if (fs::is_regular_file(p.bed_file)) return;
  if (!prepare_bed)
    prep->get("bed_file").fail("file not found: " + p.bed_file + " (odem run pours it from prepare.bed_case)");
  prepare_bed(p);
}

// [analysis]: crater metrics and figures after the run.
void read_analysis(const Table& root, SimulationConfig& config) {
  const auto a = root.optional_table("analysis", kAnalysisKeys);
  if (!a) return;
  AnalysisSpec& s = config.analysis;
  if (const auto c = a->find("crater")) s.crater = c->boolean();
  if (const auto f = a->find("figures")) s.figures = f->boolean();
  if (const auto c = a->find("center")) s.center = c->vec3();
  if (s.crater) {
    s.surface_z = a->number_or("surface_z", s.surface_z, kFinite);
    s.container_radius = a->get("container_radius").number(kPositive);
    s.bottom_height = a->number_or("bottom_height", s.bottom_height, kPositive);
  }
  if (s.figures && !s.crater) a->get("figures").fail("needs crater = true");
}

// The keys `min` and `max` of a box, max > min in every component (`min_label` for messages).
void read_box(const Table& t, const std::string& min_label, Vec3& lo, Vec3& hi) {
  lo = t.get("min").vec3();
  const Value max = t.get("max");
  hi = max.vec3();
  if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z))
    max.fail("must be greater than " + min_label + " = " + format_vector(lo) +
             " in every component");
}

void read_domain(const Table& root, SimulationConfig& config) {
  const Table domain = root.table("domain", {"min", "max"});
  read_box(domain, "domain.min", config.domain_min, config.domain_max);
}

// The index of v among a model registry's names (kernels/contact/contact_models.h).
template <std::size_t N>
std::size_t model_choice(const Value& v, const char* const (&names)[N]) {
  return choice(v, std::vector<std::string>(names, names + N));
}

void read_contact(const Table& root, SimulationConfig& config) {
  const auto contact =
      root.optional_table("contact", {"normal", "characteristic_velocity", "rolling",
                                      "rolling_stiffness"});
  if (!contact) return;
  if (const auto normal = contact->find("normal"))
    config.normal = static_cast<NormalModel>(model_choice(*normal, kNormalModelNames));
  if (config.normal == NormalModel::hooke) {
    if (!contact->has("characteristic_velocity"))
      contact->missing("characteristic_velocity", " (contact.normal is \"hooke\")");
    const Range at_least_1cm_per_s{1e-2};  // LIGGGHTS: characteristicVelocity >= 1e-2 (SI)
    config.characteristic_velocity =
        contact->get("characteristic_velocity").number(at_least_1cm_per_s);
  } else {
    contact->forbid("characteristic_velocity", "applies only to contact.normal = \"hooke\"");
  }
  if (const auto rolling = contact->find("rolling"))
    config.rolling = static_cast<RollingModel>(model_choice(*rolling, kRollingModelNames));
  if (config.rolling == RollingModel::epsd3) {
    if (!contact->has("rolling_stiffness"))
      contact->missing("rolling_stiffness", " (contact.rolling is \"epsd3\")");
    const Range at_least_1{1.0};  // LIGGGHTS: rollingStiffness >= 1 (SI)
    config.rolling_stiffness = contact->get("rolling_stiffness").number(at_least_1);
  } else {
    contact->forbid("rolling_stiffness", "applies only to contact.rolling = \"epsd3\"");
  }
}

void read_materials(const Table& root, SimulationConfig& config) {
  for (const Table& t :
       root.tables("material", {"name", "youngs_modulus", "poisson_ratio", "density"})) {
    Material m;
    const Value name = t.get("name");
    m.name = name.string();
    if (m.name.empty()) name.fail("must not be empty");
    if (config.material_index(m.name) >= 0) name.fail("duplicate material name");
    m.youngs_modulus = t.get("youngs_modulus").number(kPositive);
    m.poisson_ratio = t.get("poisson_ratio").number(kPoissonRatio);
    m.density = t.get("density").number(kPositive);
    config.materials.push_back(m);
  }
  if (config.materials.empty()) root.fail("at least one [[material]] table is required");
}

void read_pairs(const Table& root, SimulationConfig& config) {
  const auto tables =
      root.tables("pair", {"materials", "restitution", "friction", "rolling_friction",
                           "rolling_viscous_damping"});
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const Table& t = tables[i];
    const Value names = t.get("materials");
    const std::vector<Value> two = names.elements(2, "material names");
    MaterialPair p;
    p.a = material_reference(two[0], config);
    p.b = material_reference(two[1], config);
    for (std::size_t k = 0; k < config.pairs.size(); ++k) {
      const MaterialPair& q = config.pairs[k];
      if ((q.a == p.a && q.b == p.b) || (q.a == p.b && q.b == p.a))
        names.fail("duplicate pair (already given by pair[" + std::to_string(k) + "])");
    }
    p.restitution = t.get("restitution").number(kRestitution);
    p.friction = t.get("friction").number(kNonNegative);
    if (config.rolling != RollingModel::none && !t.has("rolling_friction"))
      t.missing("rolling_friction", " (contact.rolling is not \"none\")");
    p.rolling_friction = t.number_or("rolling_friction", 0.0, kNonNegative);
    if (config.rolling == RollingModel::epsd3) {
      if (!t.has("rolling_viscous_damping"))
        t.missing("rolling_viscous_damping", " (contact.rolling is \"epsd3\")");
      p.rolling_viscous_damping = t.get("rolling_viscous_damping").number(kNonNegative);
    } else {
      t.forbid("rolling_viscous_damping", "applies only to contact.rolling = \"epsd3\"");
    }
    config.pairs.push_back(p);
  }
}

void read_walls(const Table& root, SimulationConfig& config) {
  const auto tables = root.tables(
      "wall", {"type", "material", "point", "normal", "center", "radius", "z_min", "z_max"});
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const Table& t = tables[i];
    const std::vector<std::string> types = {"plane", "cylinder"};
    const std::size_t type = choice(t.get("type"), types);
    WallSpec spec;
    spec.name = "wall " + std::to_string(i) + " (" + types[type] + ")";
    Wall& w = spec.wall;
    w.material = material_reference(t.get("material"), config);
    w.z_min = -kInf;
    w.z_max = kInf;
    if (types[type] == "plane") {
      for (const char* key : {"center", "radius", "z_min", "z_max"})
        t.forbid(key, "not used by a plane wall");
      w.type = kWallPlane;
      w.point = t.get("point").vec3();
      const Value normal = t.get("normal");
      const Vec3 n = normal.vec3();
      if (norm(n) == 0.0) normal.fail("must not be the zero vector");
      w.normal = (1.0 / norm(n)) * n;
    } else {
      for (const char* key : {"point", "normal"}) t.forbid(key, "not used by a cylinder wall");
      w.type = kWallCylinder;
      const std::vector<double> center = t.get("center").numbers(2);
      w.cx = center[0];
      w.cy = center[1];
      w.radius = t.get("radius").number(kPositive);
      w.z_min = t.number_or("z_min", -kInf, kAnyOrInfinite);
      w.z_max = t.number_or("z_max", kInf, kAnyOrInfinite);
      if (!(w.z_min < w.z_max))
        t.get(t.has("z_max") ? "z_max" : "z_min").fail("z_min must be < z_max");
    }
    config.walls.push_back(spec);
  }
}

// Values given per particle: a list with one entry per particle, a list of one entry for all,
// or (when `bare` says the value is a single entry itself) that entry for all.
template <class T, class ReadOne>
std::vector<T> per_particle(const Value& v, std::size_t n, bool bare, ReadOne read_one) {
  if (bare) return std::vector<T>(n, read_one(v));
  const std::vector<Value> items = v.elements();
  if (items.size() == 1) return std::vector<T>(n, read_one(items[0]));
  if (items.size() != n)
    v.fail("has " + std::to_string(items.size()) + " entries; expected " + std::to_string(n) +
           " (one per particle) or 1 (for all)");
  std::vector<T> out;
  for (const Value& item : items) out.push_back(read_one(item));
  return out;
}

// radius = 0.1, [0.1] or [r0, r1, ...].
std::vector<double> per_particle_radii(const Value& v, std::size_t n) {
  return per_particle<double>(v, n, v.node().is_number(),
                              [](const Value& r) { return r.number(kPositive); });
}

// velocity = [vx, vy, vz], [[vx, vy, vz]] or [[...], [...], ...].
std::vector<Vec3> per_particle_vectors(const Value& v, std::size_t n) {
  const toml::array* a = v.node().as_array();
  const bool bare = a && !a->empty() && !a->get(0)->is_array();
  return per_particle<Vec3>(v, n, bare, [](const Value& x) { return x.vec3(); });
}

// A particle must start inside the domain and clear of every wall; `at` is where it was given.
void check_start_position(const SimulationConfig& config, std::size_t gid, Vec3 x, double r,
                          const Value& at) {
  const Vec3 lo = config.domain_min, hi = config.domain_max;
  const std::string particle = "particle " + std::to_string(gid) + " at " + format_vector(x);
  if (x.x < lo.x || x.y < lo.y || x.z < lo.z || x.x > hi.x || x.y > hi.y || x.z > hi.z)
    at.fail(particle + " is outside the domain " + format_vector(lo) + " .. " + format_vector(hi));
  for (const WallSpec& w : config.walls) {
    double distance = 0.0;
    Vec3 normal{};
    if (wall_distance(w.wall, x, distance, normal) &&
        distance < r * (1.0 - config.max_start_overlap))
      at.fail(particle + " with radius " + format_number(r) + " overlaps " + w.name +
              " by more than " + format_number(100 * config.max_start_overlap) +
              " % of its radius (simulation.max_start_overlap): its centre is " +
              format_number(distance) + " m from the wall surface");
  }
}

// `replicate = [nx, ny, nz]` tiles the block's particles nx x ny x nz times (as LAMMPS'
// `replicate`), copy (i, j, k) shifted by (i dx, j dy, k dz); `replicate_spacing` gives
// [dx, dy, dz], by default the extent of the particles, surfaces included (copies side by side).
void replicate_particles(const Table& block, const Value& counts, ParticleFileData& data) {
  int64_t n[3];
  const std::vector<Value> c = counts.elements(3, "integers");
  for (int a = 0; a < 3; ++a) n[a] = c[a].integer(1);
  const double copies = static_cast<double>(n[0]) * n[1] * n[2];
  if (copies * static_cast<double>(data.size()) > 1e8) counts.fail("more than 1e8 particles");
  Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
  for (std::size_t k = 0; k < data.size(); ++k) {
    const Vec3 x = data.position[k];
    const double r = data.radius[k];
    lo = {std::min(lo.x, x.x - r), std::min(lo.y, x.y - r), std::min(lo.z, x.z - r)};
    hi = {std::max(hi.x, x.x + r), std::max(hi.y, x.y + r), std::max(hi.z, x.z + r)};
  }
  Vec3 spacing = hi - lo;
  if (const auto s = block.find("replicate_spacing")) {
    const std::vector<Value> d = s->elements(3, "numbers");
    spacing = {d[0].number(kPositive), d[1].number(kPositive), d[2].number(kPositive)};
  }
  const ParticleFileData one = data;
  data = ParticleFileData{};
  for (int64_t k = 0; k < n[2]; ++k)
    for (int64_t j = 0; j < n[1]; ++j)
      for (int64_t i = 0; i < n[0]; ++i) {
        const Vec3 shift{i * spacing.x, j * spacing.y, k * spacing.z};
        for (std::size_t p = 0; p < one.size(); ++p) {
          data.position.push_back(one.position[p] + shift);
          data.radius.push_back(one.radius[p]);
          data.velocity.push_back(one.velocity[p]);
          data.angular_velocity.push_back(one.angular_velocity[p]);
        }
      }
}

void read_particle_block(const Table& block, const fs::path& base_dir, SimulationConfig& config) {
  const int material = material_reference(block.get("material"), config);
  ParticleFileData data;
  const auto file = block.find("file");
  std::vector<Value> positions;  // inline positions, for messages
  if (file) {
    block.forbid("position", "not allowed together with 'file' (the file gives the positions)");
    block.forbid("radius", "not allowed together with 'file' (the file gives the radii)");
    const std::string path = resolve_path(base_dir, file->string());
    if (!fs::is_regular_file(path)) file->fail("file not found: " + path);
    try {
      data = read_particle_file(path);
    } catch (const InputError& e) {
      file->fail(e.what());
    }
  } else {
    if (!block.has("position")) block.missing("position", " (or give 'file')");
    positions = block.get("position").elements();
    if (positions.empty()) block.get("position").fail("must list at least one position");
    for (const Value& p : positions) data.position.push_back(p.vec3());
    data.radius = per_particle_radii(block.get("radius"), positions.size());
    data.velocity.assign(positions.size(), Vec3{0, 0, 0});
    data.angular_velocity.assign(positions.size(), Vec3{0, 0, 0});
  }
  if (const auto v = block.find("velocity")) data.velocity = per_particle_vectors(*v, data.size());
  if (const auto w = block.find("angular_velocity"))
    data.angular_velocity = per_particle_vectors(*w, data.size());
  if (const auto r = block.find("replicate"))
    replicate_particles(block, *r, data);
  else
    block.forbid("replicate_spacing", "only together with 'replicate'");

  for (std::size_t k = 0; k < data.size(); ++k) {  // a replicated copy names its original
    check_start_position(config, config.particles.size(), data.position[k], data.radius[k],
                         file ? *file : positions[k % positions.size()]);
    config.particles.add(material, data.radius[k], data.position[k], data.velocity[k],
                         data.angular_velocity[k]);
  }
}

// `added` more particles from the block at `at`: the case must stay within kMaxParticles.
void check_particle_count(const SimulationConfig& config, int64_t added, const Value& at) {
  if (added > kMaxParticles - static_cast<int64_t>(config.particles.size()))
    at.fail("more than " + std::to_string(kMaxParticles) +
            " particles in all (the engine's limit)");
}

// The generator lays out whole layers of lattice sites (pitch 1.05 diameter_max) and counts the
// layers: a region so wide or so high that they would take gigabytes or overflow is refused (the
// paper's bed is 85 sites across and 190 layers high).
constexpr double kMaxLatticeSitesAcross = 2000, kMaxLatticeLayers = 1e9;

void check_lattice_extent(const Value& region, double width, double height, double diameter_max) {
  const double pitch = kGrainLatticePitch * diameter_max;
  if (!(width / pitch <= kMaxLatticeSitesAcross))
    region.fail("the region is " + format_number(std::floor(width / pitch)) +
                " lattice sites (1.05 diameter_max) wide; at most " +
                format_number(kMaxLatticeSitesAcross));
  if (!(height / pitch <= kMaxLatticeLayers))
    region.fail("the region is " + format_number(std::floor(height / pitch)) +
                " lattice layers (1.05 diameter_max) high; at most " +
                format_number(kMaxLatticeLayers));
}

// [[random_grains]]: grains on a jittered lattice in a region (host/scene/grain_generator.h).
void read_random_grains_block(const Table& block, SimulationConfig& config) {
  const int material = material_reference(block.get("material"), config);
  RandomGrainsSpec spec;
  const Value count = block.get("count");
  spec.count = count.integer(1);
  check_particle_count(config, spec.count, count);
  const Value mean = block.get("diameter_mean");
  spec.diameter_mean = mean.number(kPositive);
  spec.diameter_std = block.number_or("diameter_std", 0.0, kNonNegative);
  for (const char* key : {"diameter_min", "diameter_max"})
    if (spec.diameter_std > 0.0 && !block.has(key)) block.missing(key, " (diameter_std > 0)");
  spec.diameter_min = block.number_or("diameter_min", spec.diameter_mean, kPositive);
  spec.diameter_max = block.number_or("diameter_max", spec.diameter_mean, kPositive);
  if (spec.diameter_max < spec.diameter_min)
    block.get("diameter_max")
        .fail("must be >= diameter_min = " + format_number(spec.diameter_min));
  if (spec.diameter_mean < spec.diameter_min || spec.diameter_mean > spec.diameter_max)
    mean.fail("must be in [diameter_min, diameter_max] = [" + format_number(spec.diameter_min) +
              ", " + format_number(spec.diameter_max) + "]");
  // Drawn by rejection from the truncated Gaussian: one much wider than [min, max] is uniform
  // there in effect and takes ~std / (max - min) draws per grain (forever when min = max).
  const double widest_std = 10.0 * (spec.diameter_max - spec.diameter_min);
  if (spec.diameter_std > widest_std)
    block.get("diameter_std")
        .fail("must be at most 10 (diameter_max - diameter_min) = " + format_number(widest_std));
  const Value region = block.get("region");
  if (choice(region, {"cylinder", "box"}) == 0) {
    for (const char* key : {"min", "max"}) block.forbid(key, "not used by a cylinder region");
    spec.region = RandomGrainsSpec::Region::cylinder;
    const std::vector<double> center = block.get("center").numbers(2);
    spec.center_x = center[0];
    spec.center_y = center[1];
    spec.radius = block.get("radius").number(kPositive);
    spec.z_min = block.get("z_min").number();
    const Value z_max = block.get("z_max");
    spec.z_max = z_max.number();
    if (!(spec.z_min < spec.z_max)) z_max.fail("z_min must be < z_max");
    check_lattice_extent(region, 2.0 * spec.radius, spec.z_max - spec.z_min, spec.diameter_max);
  } else {
    for (const char* key : {"center", "radius", "z_min", "z_max"})
      block.forbid(key, "not used by a box region");
    spec.region = RandomGrainsSpec::Region::box;
    read_box(block, "min", spec.box_min, spec.box_max);
    const Vec3 extent = spec.box_max - spec.box_min;
    check_lattice_extent(region, std::max(extent.x, extent.y), extent.z, spec.diameter_max);
  }
  const auto v = block.find("velocity");
  const Vec3 velocity = v ? v->vec3() : Vec3{0, 0, 0};
  if (const auto seed = block.find("seed")) spec.seed = static_cast<uint64_t>(seed->integer(0));
  GeneratedGrains grains;
  try {
    grains = generate_random_grains(spec);
  } catch (const InputError& e) {
    count.fail(e.what());
  }
  for (std::size_t k = 0; k < grains.size(); ++k) {
    check_start_position(config, config.particles.size(), grains.position[k], grains.radius[k],
                         region);
    config.particles.add(material, grains.radius[k], grains.position[k], velocity);
  }
}

// An agglomerate is a dense packing (the paper's: 0.51). Far below this its grains hardly touch:
// the generator's rattler pass would glue them together one group at a time (each pass over all
// pairs) and its cell grid would span mostly empty space.
constexpr double kAgglomerateMinPackingFraction = 0.1;

// [[agglomerate]]: a bonded, packed sphere of grains (host/scene/agglomerate.h).
void read_agglomerate_block(const Table& block, SimulationConfig& config) {
  const int material = material_reference(block.get("material"), config);
  AgglomerateSpec spec;
  spec.density = config.materials[material].density;
  const Value grains = block.get("grains");
  spec.grains = grains.integer(1);
  check_particle_count(config, spec.grains, grains);
  spec.grain_radius = block.get("grain_radius").number(kPositive);
  const Value diameter = block.get("diameter");
  spec.diameter = diameter.number(kPositive);
  if (!(spec.diameter > 2.0 * spec.grain_radius))
    diameter.fail("must be > 2 grain_radius = " + format_number(2.0 * spec.grain_radius));
  const double phi =
      static_cast<double>(spec.grains) * std::pow(spec.grain_radius / (0.5 * spec.diameter), 3);
  if (!(phi >= kAgglomerateMinPackingFraction))
    grains.fail("packing fraction grains * grain_radius^3 / (diameter/2)^3 = " +
                format_number(phi) + " is below " + format_number(kAgglomerateMinPackingFraction) +
                ": the grains would hardly touch (lower the diameter)");
  if (phi > kAgglomerateMaxPackingFraction)
    grains.fail("packing fraction grains * grain_radius^3 / (diameter/2)^3 = " +
                format_number(phi) + " is above " +
                format_number(kAgglomerateMaxPackingFraction) +
                ", the densest random packing the generator makes");
  const Value center = block.get("center");
  spec.center = center.vec3();
  if (const auto v = block.find("velocity")) spec.velocity = v->vec3();
  if (const auto axis = block.find("spin_axis")) {
    spec.spin_axis = axis->vec3();
    if (norm(spec.spin_axis) == 0.0) axis->fail("must not be the zero vector");
  }
  if (const auto ratio = block.find("spin_energy_ratio")) {
    spec.spin_energy_ratio = ratio->number(kNonNegative);
    if (spec.spin_energy_ratio > 0.0 && norm(spec.velocity) == 0.0)
      ratio->fail("needs a nonzero velocity (the spin energy is this ratio times 1/2 M |v|^2)");
  }
  spec.bond_gap = block.number_or("bond_gap", spec.bond_gap, Range{0.0, 1.0, true, true});
  if (const auto seed = block.find("seed")) spec.seed = static_cast<uint64_t>(seed->integer(0));
  Agglomerate a;
  try {
    a = generate_agglomerate(spec);
  } catch (const InputError& e) {
    grains.fail(e.what());
  }
  const std::size_t first = config.particles.size();
  if (const auto o =
          find_agglomerate_overlap(config.particles, first, a, spec.center, spec.diameter))
    center.fail("grain " + std::to_string(o->grain) + " (particle " +
                std::to_string(first + o->grain) + ") at " +
                format_vector(a.position[o->grain]) + " overlaps particle " +
                std::to_string(o->particle) + " at " +
                format_vector(config.particles.position[o->particle]) + ": centre distance " +
                format_number(o->distance) + " m < sum of radii " + format_number(o->contact) +
                " m");
  for (std::size_t k = 0; k < a.size(); ++k) {
    check_start_position(config, first + k, a.position[k], a.grain_radius, center);
    config.particles.add(material, a.grain_radius, a.position[k], a.velocity[k],
                         a.angular_velocity, kFlagProjectile);
  }
  for (const auto& [i, j] : a.bonds)
    config.bonds.push_back(BondSpec{static_cast<int64_t>(first) + i,
                                    static_cast<int64_t>(first) + j});
  a.report.first_id = static_cast<int64_t>(first);
  config.agglomerates.push_back(a.report);
}

// Global ids: [[particles]] blocks first, then [[random_grains]], then [[agglomerate]], each kind
// in file order.
void read_particles(const Table& root, const fs::path& base_dir, SimulationConfig& config) {
  const auto blocks = root.tables(
      "particles", {"material", "file", "position", "radius", "velocity", "angular_velocity",
                    "replicate", "replicate_spacing"});
  for (const Table& block : blocks) read_particle_block(block, base_dir, config);
  for (const Table& block : root.tables(
           "random_grains", {"material", "count", "diameter_mean", "diameter_std", "diameter_min",
                             "diameter_max", "region", "center", "radius", "z_min", "z_max",
                             "min", "max", "velocity", "seed"}))
    read_random_grains_block(block, config);
  for (const Table& block : root.tables(
           "agglomerate", {"material", "grains", "grain_radius", "diameter", "center",
                           "velocity", "spin_axis", "spin_energy_ratio", "bond_gap", "seed"}))
    read_agglomerate_block(block, config);
  if (config.particles.size() == 0)
    root.fail("at least one [[particles]] block is required (or [[random_grains]], "
              "[[agglomerate]])");
}

// [bond]: the bond model, required exactly when an [[agglomerate]] makes bonds.
void read_bond(const Table& root, SimulationConfig& config) {
  const auto bond = root.optional_table(
      "bond", {"youngs_modulus", "poisson_ratio", "radius_ratio", "damping", "tensile_strength",
               "shear_strength", "tension_only"});
  if (!bond) {
    if (!config.agglomerates.empty())
      root.fail("missing required table [bond] (the [[agglomerate]] blocks make bonds)");
    return;
  }
  if (config.agglomerates.empty())
    bond->fail("no [[agglomerate]] block makes bonds for it (remove [bond] or add one)");
  BondModelSpec& b = config.bond_model;
  b.youngs_modulus = bond->get("youngs_modulus").number(kPositive);
  b.poisson_ratio = bond->get("poisson_ratio").number(kPoissonRatio);
  b.radius_ratio = bond->get("radius_ratio").number(Range{0.0, 1.0, true, false});
  b.damping = bond->number_or("damping", 0.0, kNonNegative);
  b.tensile_strength = bond->get("tensile_strength").number(kPositive);
  b.shear_strength = bond->get("shear_strength").number(kPositive);
  if (const auto t = bond->find("tension_only")) b.tension_only = t->boolean();
}

// Every material pair that can touch needs a [[pair]]: particle-particle and particle-wall.
void check_pairs_present(const Table& root, const SimulationConfig& config) {
  const std::set<int> particle_materials(config.particles.material.begin(),
                                         config.particles.material.end());
  std::set<int> wall_materials;
  for (const WallSpec& w : config.walls) wall_materials.insert(w.wall.material);
  auto require = [&](int a, int b, const std::string& why) {
    for (const MaterialPair& p : config.pairs)
      if ((p.a == a && p.b == b) || (p.a == b && p.b == a)) return;
    const std::string& na = config.materials[a].name;
    const std::string& nb = config.materials[b].name;
    root.fail("missing [[pair]] with materials = [\"" + na + "\", \"" + nb + "\"] (" + why + ")");
  };
  for (int a : particle_materials)
    for (int b : particle_materials)
      if (b >= a) require(a, b, "particles of both materials are present");
  for (int a : particle_materials)
    for (int w : wall_materials)
      require(a, w,
              "'" + config.materials[a].name + "' particles meet '" + config.materials[w].name +
                  "' walls");
}

void read_output(const Table& root, const fs::path& base_dir, SimulationConfig& config) {
  const auto out = root.optional_table(
      "output",
      {"dir", "snapshot_every", "track", "track_every", "progress_every", "checkpoint_every",
       "checkpoint_wall_interval"});
  OutputSpec& o = config.output;
  if (!out) {
    o.dir = resolve_path(base_dir, o.dir);
    return;
  }
  if (const auto dir = out->find("dir"); dir && dir->string().empty())
    dir->fail("must not be empty");
  o.dir = resolve_path(base_dir, out->string_or("dir", o.dir));
  o.snapshot_every = out->number_or("snapshot_every", o.snapshot_every, kNonNegative);
  if (const auto every = out->find("track_every")) o.track_every = every->integer(1);
  o.progress_every = out->number_or("progress_every", o.progress_every, kPositive);
  o.checkpoint_every = out->number_or("checkpoint_every", o.checkpoint_every, kNonNegative);
  o.checkpoint_wall_interval =
      out->number_or("checkpoint_wall_interval", o.checkpoint_wall_interval, kNonNegative);
  if (const auto track = out->find("track")) {
    const int64_t n = static_cast<int64_t>(config.particles.size());
    for (const Value& id : track->elements()) {
      const int64_t gid = id.integer(0);
      if (gid >= n)
        id.fail("no particle with this id (the case has " + std::to_string(n) +
                " particles, ids 0 to " + std::to_string(n - 1) + ")");
      if (std::find(o.track.begin(), o.track.end(), gid) != o.track.end()) id.fail("listed twice");
      o.track.push_back(gid);
    }
  }
}

SimulationConfig read_case(const Value& root_value, const fs::path& base_dir,
                           const std::string& label, const BedPreparer& prepare_bed) {
  const Table root(root_value, {"name", "simulation", "domain", "contact", "material", "pair",
                                "wall", "particles", "random_grains", "agglomerate", "bond",
                                "output", "prepare", "analysis"});
  SimulationConfig config;
  config.case_file = label;
  config.case_name = root.string_or("name", fs::path(label).stem().string());
  if (config.case_name.empty()) root.get("name").fail("must not be empty");
  read_simulation(root, config);
  read_domain(root, config);
  read_contact(root, config);
  read_materials(root, config);
  read_pairs(root, config);
  read_walls(root, config);
  read_prepare(root, base_dir, prepare_bed, config);
  read_particles(root, base_dir, config);
  read_bond(root, config);
  check_pairs_present(root, config);
  read_output(root, base_dir, config);
  read_analysis(root, config);
  return config;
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

SimulationConfig load(const std::string& text, const fs::path& base_dir, const std::string& label,
                      const std::vector<std::string>& overrides, const BedPreparer& prepare_bed) {
  const Source source(label);
  auto parsed = parse_toml(text, label);
  if (const auto* e = std::get_if<toml::parse_error>(&parsed))
    throw InputError(source.where(e->source()) +
                     ": TOML syntax error: " + std::string(e->description()));
  toml::table& root = std::get<toml::table>(parsed);
  for (const std::string& o : overrides) apply_override(root, o);
  return read_case(Value(source, root, "", toml::source_region{}), base_dir, label, prepare_bed);
}

}  // namespace

SimulationConfig load_case_file(const std::string& path, const std::vector<std::string>& overrides,
                                const BedPreparer& prepare_bed) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open case file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return load(text.str(), fs::absolute(path).parent_path(), path, overrides, prepare_bed);
}

SimulationConfig load_case_string(const std::string& toml_text, const std::string& base_dir,
                                  const std::string& name_for_messages,
                                  const std::vector<std::string>& overrides,
                                  const BedPreparer& prepare_bed) {
  return load(toml_text, base_dir, name_for_messages, overrides, prepare_bed);
}

}  // namespace odem
