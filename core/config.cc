#include "core/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

namespace budvln::config {

std::string_view TypeName(Type type) {
  switch (type) {
    case Type::kBool:
      return "a boolean";
    case Type::kInt:
      return "an integer";
    case Type::kFloat:
      return "a number";
    case Type::kString:
      return "a string";
    case Type::kIntList:
      return "a list of integers";
    case Type::kFloatList:
      return "a list of numbers";
    case Type::kStringList:
      return "a list of strings";
  }
  return "?";
}

size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

namespace {
// "a.b.c" -> {"a", "a.b"}
std::vector<std::string> SectionsOf(const std::string& key) {
  std::vector<std::string> out;
  for (size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', dot + 1)) {
    out.push_back(key.substr(0, dot));
  }
  return out;
}
}  // namespace

void Schema::Add(KeySpec spec) {
  BUDVLN_CHECK(index_.find(spec.key) == index_.end()) << "config key declared twice: " << spec.key;
  // Sections are declared contiguously, so the YAML of a config has each
  // section once: a section left by the previous key may not be reopened.
  const std::vector<std::string> sections = SectionsOf(spec.key);
  if (!keys_.empty()) {
    for (const auto& prev : SectionsOf(keys_.back().key)) {
      if (std::find(sections.begin(), sections.end(), prev) == sections.end()) {
        closed_sections_.insert(prev);
      }
    }
  }
  for (const auto& sec : sections) {
    BUDVLN_CHECK(closed_sections_.count(sec) == 0)
        << "config section '" << sec << "' is declared in two places (key " << spec.key << ")";
  }
  index_.emplace(spec.key, keys_.size());
  keys_.push_back(std::move(spec));
}

const KeySpec* Schema::Find(std::string_view key) const {
  auto it = index_.find(key);
  return it == index_.end() ? nullptr : &keys_[it->second];
}

bool Schema::IsSection(std::string_view prefix) const {
  const std::string p = std::string(prefix) + ".";
  auto it = index_.lower_bound(p);
  return it != index_.end() && it->first.compare(0, p.size(), p) == 0;
}

std::string Schema::Closest(std::string_view key) const {
  std::string best;
  size_t best_d = std::numeric_limits<size_t>::max();
  // Candidates are the keys and their sections ("train" for "train.lr"), so a
  // misspelt section is matched to a section, not to one of its keys.
  auto consider = [&](std::string_view candidate) {
    const size_t d = EditDistance(key, candidate);
    if (d < best_d) {
      best_d = d;
      best = std::string(candidate);
    }
  };
  for (const auto& s : keys_) {
    consider(s.key);
    for (size_t dot = s.key.find('.'); dot != std::string::npos; dot = s.key.find('.', dot + 1)) {
      consider(std::string_view(s.key).substr(0, dot));
    }
  }
  // Suggest only plausible typos: at most a third of the key's length.
  if (best_d > std::max<size_t>(2, key.size() / 3)) return "";
  return best;
}

namespace {

std::string Where(const std::string& source, const YAML::Node& node) {
  if (source == "--set") return source;
  const auto mark = node.Mark();
  if (mark.line < 0) return source;
  return source + ":" + std::to_string(mark.line + 1);
}

std::string Show(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

void CheckNumber(const KeySpec& spec, double v, const std::string& where) {
  if (!std::isfinite(v)) Fail("{}: key '{}': {} is not a finite number", where, spec.key, v);
  if (spec.limits.min && v < *spec.limits.min) {
    Fail("{}: key '{}': {} is below the minimum {}", where, spec.key, v, *spec.limits.min);
  }
  if (spec.limits.max && v > *spec.limits.max) {
    Fail("{}: key '{}': {} is above the maximum {}", where, spec.key, v, *spec.limits.max);
  }
}

template <typename T>
T Scalar(const KeySpec& spec, const YAML::Node& node, const std::string& where) {
  if (!node.IsScalar()) {
    Fail("{}: key '{}': expected {}, got {}", where, spec.key, TypeName(spec.type), Show(node));
  }
  T out{};
  if (!YAML::convert<T>::decode(node, out)) {
    Fail("{}: key '{}': expected {}, got '{}'", where, spec.key,
         TypeName(internal::TypeOf<T>::kType), node.Scalar());
  }
  return out;
}

template <typename T>
std::vector<T> List(const KeySpec& spec, const YAML::Node& node, const std::string& where) {
  if (!node.IsSequence()) {
    Fail("{}: key '{}': expected {}, got {}", where, spec.key, TypeName(spec.type), Show(node));
  }
  std::vector<T> out;
  for (const auto& item : node) out.push_back(Scalar<T>(spec, item, where));
  return out;
}

// Config strings are single-line text: a control character (a lone carriage
// return, say) would not survive being written back as YAML.
const std::string& CheckText(const KeySpec& spec, const std::string& v, const std::string& where) {
  for (const unsigned char c : v) {
    if (c < 0x20 || c == 0x7f) {
      Fail(
          "{}: key '{}': the value has a control character (0x{:02x}); config strings are "
          "single-line text",
          where, spec.key, c);
    }
  }
  return v;
}

Value Convert(const KeySpec& spec, const YAML::Node& node, const std::string& where) {
  switch (spec.type) {
    case Type::kBool:
      return Scalar<bool>(spec, node, where);
    case Type::kInt: {
      auto v = Scalar<int64_t>(spec, node, where);
      CheckNumber(spec, static_cast<double>(v), where);
      return v;
    }
    case Type::kFloat: {
      auto v = Scalar<double>(spec, node, where);
      CheckNumber(spec, v, where);
      return v;
    }
    case Type::kString: {
      auto v = Scalar<std::string>(spec, node, where);
      CheckText(spec, v, where);
      const auto& c = spec.limits.choices;
      if (!c.empty() && std::find(c.begin(), c.end(), v) == c.end()) {
        std::string all;
        for (const auto& s : c) all += (all.empty() ? "" : ", ") + s;
        Fail("{}: key '{}': '{}' is not one of: {}", where, spec.key, v, all);
      }
      return v;
    }
    case Type::kIntList: {
      auto v = List<int64_t>(spec, node, where);
      for (auto x : v) CheckNumber(spec, static_cast<double>(x), where);
      return v;
    }
    case Type::kFloatList: {
      auto v = List<double>(spec, node, where);
      for (auto x : v) CheckNumber(spec, x, where);
      return v;
    }
    case Type::kStringList: {
      auto v = List<std::string>(spec, node, where);
      for (const auto& x : v) CheckText(spec, x, where);
      return v;
    }
  }
  return {};
}

}  // namespace

// Walks a YAML tree and assigns every leaf to its declared key.
class Loader {
 public:
  Loader(Config* config, std::string source) : config_(config), source_(std::move(source)) {}

  void Walk(const YAML::Node& node, const std::string& prefix) {
    if (!node.IsMap()) {
      Fail("{}: expected a mapping of keys{}", Where(source_, node),
           prefix.empty() ? "" : " under '" + prefix + "'");
    }
    std::set<std::string> seen;
    for (const auto& kv : node) {
      // A key must be a plain name: YAML also allows a mapping or a list as
      // a key ("? {a: 1}: 2"), which as<std::string> would throw on.
      if (!kv.first.IsScalar()) {
        Fail("{}: a key{} is not a name (a mapping or a list used as a key)",
             Where(source_, kv.first), prefix.empty() ? "" : " under '" + prefix + "'");
      }
      const std::string name = kv.first.as<std::string>();
      const std::string key = prefix.empty() ? name : fmt::format("{}.{}", prefix, name);
      // YAML parsers keep both entries of a repeated key; silently taking
      // one would drop settings the user wrote.
      if (!seen.insert(name).second) {
        Fail("{}: duplicate key '{}' (each key may appear once in a mapping)",
             Where(source_, kv.first), key);
      }
      const KeySpec* spec = config_->schema_->Find(key);
      if (spec != nullptr) {
        Leaf(*spec, kv.second, Where(source_, kv.first));
      } else if (config_->schema_->IsSection(key)) {
        Walk(kv.second, key);
      } else {
        Unknown(key, Where(source_, kv.first));
      }
    }
  }

  void Leaf(const KeySpec& spec, const YAML::Node& value, const std::string& where) {
    config_->Assign(spec, Convert(spec, value, where), where);
  }

  [[noreturn]] void Unknown(const std::string& key, const std::string& where) {
    const std::string near = config_->schema_->Closest(key);
    if (near.empty()) Fail("{}: unknown key '{}'", where, key);
    Fail("{}: unknown key '{}' (did you mean '{}'?)", where, key, near);
  }

 private:
  Config* config_;
  std::string source_;
};

Config::Config(const Schema& schema) : schema_(&schema) {
  for (const auto& s : schema.keys()) values_[s.key] = Entry{s.default_value, "default"};
}

Config Config::Load(const Schema& schema, const std::string& path,
                    const std::vector<std::string>& overrides) {
  Config config(schema);
  if (!path.empty()) {
    std::ifstream in(path);
    if (!in) {
      Fail("cannot open config file '{}': {}", path, std::generic_category().message(errno));
    }
    YAML::Node root;
    try {
      root = YAML::Load(in);
    } catch (const YAML::Exception& e) {
      Fail("{}:{}: invalid YAML: {}", path, e.mark.line + 1, e.msg);
    }
    if (!root.IsNull()) Loader(&config, path).Walk(root, "");
  }
  for (const auto& o : overrides) config.Override(o);
  return config;
}

void Config::Override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  const std::string where = "--set " + assignment;
  if (eq == std::string::npos || eq == 0) Fail("{}: expected key=value", where);
  const std::string key = assignment.substr(0, eq);
  const KeySpec* spec = schema_->Find(key);
  Loader loader(this, "--set");
  if (spec == nullptr) loader.Unknown(key, where);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    Fail("{}: invalid value: {}", where, e.msg);
  }
  Assign(*spec, Convert(*spec, value, where), "--set");
}

void Config::Assign(const KeySpec& spec, Value value, std::string origin) {
  values_[spec.key] = Entry{std::move(value), std::move(origin)};
}

const Config::Entry& Config::At(std::string_view key, Type type) const {
  auto it = values_.find(key);
  BUDVLN_CHECK(it != values_.end()) << "undeclared config key '" << key << "'";
  BUDVLN_CHECK(schema_->Find(key)->type == type)
      << "config key '" << key << "' is " << TypeName(schema_->Find(key)->type) << ", not "
      << TypeName(type);
  return it->second;
}

bool Config::GetBool(std::string_view k) const { return std::get<bool>(At(k, Type::kBool).value); }
int64_t Config::GetInt(std::string_view k) const {
  return std::get<int64_t>(At(k, Type::kInt).value);
}
double Config::GetFloat(std::string_view k) const {
  return std::get<double>(At(k, Type::kFloat).value);
}
const std::string& Config::GetString(std::string_view k) const {
  return std::get<std::string>(At(k, Type::kString).value);
}
const std::vector<int64_t>& Config::GetIntList(std::string_view k) const {
  return std::get<std::vector<int64_t>>(At(k, Type::kIntList).value);
}
const std::vector<double>& Config::GetFloatList(std::string_view k) const {
  return std::get<std::vector<double>>(At(k, Type::kFloatList).value);
}
const std::vector<std::string>& Config::GetStringList(std::string_view k) const {
  return std::get<std::vector<std::string>>(At(k, Type::kStringList).value);
}

const std::string& Config::Origin(std::string_view key) const {
  auto it = values_.find(key);
  BUDVLN_CHECK(it != values_.end()) << "undeclared config key '" << key << "'";
  return it->second.origin;
}

namespace {

YAML::Node ToNode(const Value& v) {
  YAML::Node n;
  std::visit(
      [&n](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, double>) {
          // Shortest text that reads back to the same double, always with a
          // '.' or exponent so it stays a float in YAML.
          std::string s = fmt::format("{}", x);
          if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
          n = s;
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          n = YAML::Node(YAML::NodeType::Sequence);
          for (double d : x) n.push_back(ToNode(d));
          n.SetStyle(YAML::EmitterStyle::Flow);
        } else if constexpr (std::is_same_v<T, std::vector<int64_t>> ||
                             std::is_same_v<T, std::vector<std::string>>) {
          n = YAML::Node(YAML::NodeType::Sequence);
          for (const auto& e : x) n.push_back(e);
          n.SetStyle(YAML::EmitterStyle::Flow);
        } else {
          n = x;
        }
      },
      v);
  return n;
}

}  // namespace

std::string Config::ToYaml(bool docs) const {
  // Keys in declaration order, grouped by section path; each leaf's value is
  // emitted by yaml-cpp (so strings are quoted when they need to be), the
  // layout and the doc comments by us.
  std::string out;
  std::vector<std::string> open;  // section components currently open
  for (const auto& spec : schema_->keys()) {
    std::vector<std::string> parts;
    std::stringstream ss(spec.key);
    for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
    const std::string leaf = parts.back();
    parts.pop_back();
    size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common]) {
      ++common;
    }
    open.resize(common);
    for (size_t i = common; i < parts.size(); ++i) {
      out += std::string(2 * i, ' ') + parts[i] + ":\n";
      open.push_back(parts[i]);
    }
    const std::string indent(2 * parts.size(), ' ');
    if (docs) out += indent + "# " + spec.doc + "\n";
    YAML::Emitter value;
    value << ToNode(values_.at(spec.key).value);
    out += indent + leaf + ": " + value.c_str() + "\n";
  }
  return out;
}

}  // namespace budvln::config
