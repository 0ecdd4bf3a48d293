// Configuration: a schema of typed keys, YAML files and --set overrides.
//
// Every key is declared exactly once, with its type, default, limits and a
// one-line doc, by the module that owns it, through a Section (below) bound to
// the module's plain config struct. The `budvln` command gathers every
// module's sections into one Schema, then builds a Config from the defaults, a
// YAML file and `--set a.b.c=value` overrides, in that order. Anything the
// schema does not allow is an Error naming the file, the line and the key:
//
//   configs/x.yaml:7: unknown key 'train.lrr' (did you mean 'train.lr'?)
//   configs/x.yaml:3: key 'env.max_steps': expected an integer, got 'many'
//   --set env.turn_deg=-5: key 'env.turn_deg': -5 is below the minimum 0.1
//
// Thread safety: Schema and Config are immutable once built and may be read
// from any thread.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/error.h"

namespace budvln::config {

enum class Type { kBool, kInt, kFloat, kString, kIntList, kFloatList, kStringList };

using Value = std::variant<bool, int64_t, double, std::string, std::vector<int64_t>,
                           std::vector<double>, std::vector<std::string>>;

std::string_view TypeName(Type type);

// Limits of a key: numeric bounds (inclusive; applied to every element of a
// list) and, for strings, the allowed choices.
struct Limits {
  std::optional<double> min;
  std::optional<double> max;
  std::vector<std::string> choices;
};

struct KeySpec {
  std::string key;  // dotted path, e.g. "env.forward_step_m"
  Type type = Type::kInt;
  Value default_value;
  std::string doc;
  Limits limits;
};

// The set of valid keys. Add() is for start-up; a duplicate key is a bug.
class Schema {
 public:
  void Add(KeySpec spec);
  // nullptr when the key is not declared.
  const KeySpec* Find(std::string_view key) const;
  // The declared key closest to `key` by edit distance (empty if none close).
  std::string Closest(std::string_view key) const;
  // True when `prefix` is a proper prefix (a section) of some key.
  bool IsSection(std::string_view prefix) const;
  const std::vector<KeySpec>& keys() const { return keys_; }

 private:
  std::vector<KeySpec> keys_;
  std::map<std::string, size_t, std::less<>> index_;
  std::set<std::string> closed_sections_;
};

// An effective configuration: every key of the schema with a value.
class Config {
 public:
  // All defaults.
  explicit Config(const Schema& schema);

  // Defaults, then the YAML file at `path` (unless empty), then each override
  // "a.b.c=value" (value in YAML syntax: 3, 0.5, true, text, [1, 2]).
  // Throws Error on a missing file, invalid YAML, unknown key, wrong type or
  // out-of-range value.
  static Config Load(const Schema& schema, const std::string& path,
                     const std::vector<std::string>& overrides);

  // Applies one "a.b.c=value" override; throws Error like Load().
  void Override(const std::string& assignment);

  // Typed getters. Asking for an undeclared key or with the wrong type is a
  // programming error (CHECK).
  bool GetBool(std::string_view key) const;
  int64_t GetInt(std::string_view key) const;
  double GetFloat(std::string_view key) const;
  const std::string& GetString(std::string_view key) const;
  const std::vector<int64_t>& GetIntList(std::string_view key) const;
  const std::vector<double>& GetFloatList(std::string_view key) const;
  const std::vector<std::string>& GetStringList(std::string_view key) const;

  // Where a key's value came from: "default", "<file>:<line>" or "--set".
  const std::string& Origin(std::string_view key) const;

  // The whole configuration as nested YAML; with `docs`, each key is
  // preceded by its doc line. Load(ToYaml()) gives back an equal Config.
  std::string ToYaml(bool docs = false) const;

  const Schema& schema() const { return *schema_; }

 private:
  struct Entry {
    Value value;
    std::string origin;
  };
  const Entry& At(std::string_view key, Type type) const;
  void Assign(const KeySpec& spec, Value value, std::string origin);

  const Schema* schema_;
  std::map<std::string, Entry, std::less<>> values_;

  friend class Loader;
};

namespace internal {
template <typename T>
struct TypeOf;
template <>
struct TypeOf<bool> {
  static constexpr Type kType = Type::kBool;
};
template <>
struct TypeOf<int> {
  static constexpr Type kType = Type::kInt;
};
template <>
struct TypeOf<int64_t> {
  static constexpr Type kType = Type::kInt;
};
template <>
struct TypeOf<uint64_t> {
  static constexpr Type kType = Type::kInt;
};
template <>
struct TypeOf<float> {
  static constexpr Type kType = Type::kFloat;
};
template <>
struct TypeOf<double> {
  static constexpr Type kType = Type::kFloat;
};
template <>
struct TypeOf<std::string> {
  static constexpr Type kType = Type::kString;
};
template <>
struct TypeOf<std::vector<int>> {
  static constexpr Type kType = Type::kIntList;
};
template <>
struct TypeOf<std::vector<int64_t>> {
  static constexpr Type kType = Type::kIntList;
};
template <>
struct TypeOf<std::vector<float>> {
  static constexpr Type kType = Type::kFloatList;
};
template <>
struct TypeOf<std::vector<double>> {
  static constexpr Type kType = Type::kFloatList;
};
template <>
struct TypeOf<std::vector<std::string>> {
  static constexpr Type kType = Type::kStringList;
};

template <typename T>
Value ToValue(const T& v) {
  // The bool and string branches read alike but convert different types.
  if constexpr (std::is_same_v<T, bool>) {  // NOLINT(bugprone-branch-clone)
    return v;
  } else if constexpr (std::is_integral_v<T>) {
    return static_cast<int64_t>(v);
  } else if constexpr (std::is_floating_point_v<T>) {
    return static_cast<double>(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return v;
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    return v;
  } else if constexpr (std::is_integral_v<typename T::value_type>) {
    return std::vector<int64_t>(v.begin(), v.end());
  } else {
    return std::vector<double>(v.begin(), v.end());
  }
}

template <typename T>
T FromConfig(const Config& c, const std::string& key) {
  if constexpr (std::is_same_v<T, bool>) {
    return c.GetBool(key);
  } else if constexpr (std::is_integral_v<T>) {
    return static_cast<T>(c.GetInt(key));
  } else if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(c.GetFloat(key));
  } else if constexpr (std::is_same_v<T, std::string>) {
    return c.GetString(key);
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    return c.GetStringList(key);
  } else if constexpr (std::is_integral_v<typename T::value_type>) {
    const auto& l = c.GetIntList(key);
    return T(l.begin(), l.end());
  } else {
    const auto& l = c.GetFloatList(key);
    return T(l.begin(), l.end());
  }
}
}  // namespace internal

// Binds the keys "<prefix>.<name>" to the fields of a plain struct S. The
// default of each key is the field's value in a default-constructed S, so it is
// written once, in the struct. Typical use, in the module that owns S:
//
//   const config::Section<EnvConfig>& EnvConfigSection() {
//     static const auto* section = &(new config::Section<EnvConfig>("env"))
//         ->Key("forward_step_m", &EnvConfig::forward_step_m, "Forward step (m)", {0.01, 2.0});
//     return *section;
//   }
template <typename S>
class Section {
 public:
  explicit Section(std::string prefix) : prefix_(std::move(prefix)) {}

  template <typename T>
  Section& Key(const std::string& name, T S::*field, std::string doc, Limits limits = {}) {
    const S defaults{};
    KeySpec spec;
    spec.key = prefix_.empty() ? name : prefix_ + "." + name;
    spec.type = internal::TypeOf<T>::kType;
    spec.default_value = internal::ToValue(defaults.*field);
    spec.doc = std::move(doc);
    spec.limits = std::move(limits);
    const std::string key = spec.key;
    readers_.push_back(
        [key, field](const Config& c, S* out) { out->*field = internal::FromConfig<T>(c, key); });
    specs_.push_back(std::move(spec));
    return *this;
  }

  void Declare(Schema* schema) const {
    for (const auto& s : specs_) schema->Add(s);
  }

  S Read(const Config& config) const {
    S out{};
    for (const auto& r : readers_) r(config, &out);
    return out;
  }

  const std::string& prefix() const { return prefix_; }

 private:
  std::string prefix_;
  std::vector<KeySpec> specs_;
  std::vector<std::function<void(const Config&, S*)>> readers_;
};

// Levenshtein distance, exposed for tests.
size_t EditDistance(std::string_view a, std::string_view b);

}  // namespace budvln::config
