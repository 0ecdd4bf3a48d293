// Records as JSON objects, derived from their field lists (ForEachField:
// core/records.h, env/metrics.h, learner/run_state.h): every member under its
// list name, a '.' in the name nesting it ("seconds.render" is
// {"seconds": {"render": ...}}). Members map as
//   numbers, bools, strings   themselves (a non-finite double as null, which
//                             JSON cannot write otherwise, read back as
//                             +infinity: an unreachable goal's distance)
//   std::array                an array, or {element name: value} when the
//                             list names its elements (an enum's counts)
//   std::vector               an array
//   std::map                  an object (integer keys in decimal)
//   std::optional             null when empty
//   a record                  an object, recursively
//
// With Members::kCounters only the members marked counter are written or
// read (Status's counters: the actors' totals).
//
// Includes nlohmann/json (env and learner link it).
//
// Thread safety: pure functions.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/records.h"

namespace budvln::env {

enum class Members { kAll, kCounters };

template <typename R>
nlohmann::json ToJson(const R& r, Members which = Members::kAll);
template <typename R>
void FromJson(const nlohmann::json& j, const std::string& where, R* r,
              Members which = Members::kAll);

namespace record_json_internal {

// The JSON pointer of a list name: "seconds.render" -> /seconds/render.
inline nlohmann::json::json_pointer Pointer(std::string_view name) {
  std::string p = "/";
  for (const char c : name) p += c == '.' ? '/' : c;
  return nlohmann::json::json_pointer(p);
}

template <typename T>
struct Kind {
  static constexpr bool array = false, vector = false, map = false, optional = false;
};
template <typename T, size_t N>
struct Kind<std::array<T, N>> : Kind<void> {
  static constexpr bool array = true;
};
template <typename T>
struct Kind<std::vector<T>> : Kind<void> {
  static constexpr bool vector = true;
};
template <typename K, typename V>
struct Kind<std::map<K, V>> : Kind<void> {
  static constexpr bool map = true;
};
template <typename T>
struct Kind<std::optional<T>> : Kind<void> {
  static constexpr bool optional = true;
};

template <typename T>
concept Record = requires(const T& r) {
  ForEachField([](const Field&, const auto&) {}, r);
};

template <typename T>
nlohmann::json Value(const T& v, const Field& f) {
  if constexpr (Record<T>) {
    return ToJson(v);
  } else if constexpr (Kind<T>::array || Kind<T>::vector) {
    if (f.element != nullptr) {
      nlohmann::json out = nlohmann::json::object();
      for (size_t i = 0; i < v.size(); ++i) out[f.element(static_cast<int>(i))] = Value(v[i], f);
      return out;
    }
    nlohmann::json out = nlohmann::json::array();
    for (const auto& x : v) out.push_back(Value(x, f));
    return out;
  } else if constexpr (Kind<T>::map) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [k, x] : v) {
      if constexpr (std::is_arithmetic_v<std::remove_cvref_t<decltype(k)>>) {
        out[std::to_string(k)] = Value(x, f);
      } else {
        out[k] = Value(x, f);
      }
    }
    return out;
  } else if constexpr (Kind<T>::optional) {
    return v ? Value(*v, f) : nlohmann::json(nullptr);
  } else {
    return v;
  }
}

template <typename T>
void Read(const nlohmann::json& j, const Field& f, const std::string& where, T* v) {
  if constexpr (Record<T>) {
    FromJson(j, where + ": " + f.name, v);
  } else if constexpr (Kind<T>::array) {
    for (size_t i = 0; i < v->size(); ++i) {
      const int e = static_cast<int>(i);
      const bool named = f.element != nullptr;
      if (named ? !j.is_object() || !j.contains(f.element(e)) : !j.is_array() || i >= j.size()) {
        Fail("{}: '{}' has no element {}", where, f.name,
             named ? std::string(f.element(e)) : std::to_string(i));
      }
      Read(named ? j[f.element(e)] : j[i], f, where, &(*v)[i]);
    }
  } else if constexpr (Kind<T>::vector) {
    if (!j.is_array()) Fail("{}: key '{}' is not an array", where, f.name);
    v->assign(j.size(), {});
    for (size_t i = 0; i < j.size(); ++i) Read(j[i], f, where, &(*v)[i]);
  } else if constexpr (Kind<T>::map) {
    if (!j.is_object()) Fail("{}: key '{}' is not an object", where, f.name);
    v->clear();
    for (const auto& [key, x] : j.items()) {
      using K = typename T::key_type;
      K k{};
      if constexpr (std::is_integral_v<K>) {
        size_t used = 0;
        try {
          k = static_cast<K>(std::stoull(key, &used));
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != key.size()) {
          Fail("{}: '{}' has a key '{}' that is not a number", where, f.name, key);
        }
      } else {
        k = key;
      }
      Read(x, f, where + ": " + f.name, &(*v)[k]);
    }
  } else if constexpr (Kind<T>::optional) {
    if (j.is_null()) {
      v->reset();
    } else {
      v->emplace();
      Read(j, f, where, &**v);
    }
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) Fail("{}: key '{}' is not true or false", where, f.name);
    *v = j.get<bool>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (j.is_null()) {
      *v = std::numeric_limits<T>::infinity();
    } else if (j.is_number()) {
      *v = j.get<T>();
    } else {
      Fail("{}: key '{}' is not a number", where, f.name);
    }
  } else if constexpr (std::is_arithmetic_v<T>) {
    if (!j.is_number_integer()) Fail("{}: key '{}' is not an integer", where, f.name);
    *v = j.get<T>();
  } else {
    static_assert(std::is_same_v<T, std::string>, "a member record JSON cannot read");
    if (!j.is_string()) Fail("{}: key '{}' is not a string", where, f.name);
    *v = j.get<std::string>();
  }
}

}  // namespace record_json_internal

template <typename R>
nlohmann::json ToJson(const R& r, Members which) {
  nlohmann::json j = nlohmann::json::object();
  ForEachField(
      [&](const Field& f, const auto& v) {
        if (which == Members::kAll || f.counter) {
          j[record_json_internal::Pointer(f.name)] = record_json_internal::Value(v, f);
        }
      },
      r);
  return j;
}

// Reads what ToJson wrote into *r. A key ToJson would have written and `j`
// lacks is an Error naming `where` and the key, unless `optional(field)`
// says it may be absent (then the member keeps its value).
template <typename R, typename Optional>
void FromJson(const nlohmann::json& j, const std::string& where, R* r, Members which,
              Optional optional) {
  if (!j.is_object()) Fail("{}: not a JSON object", where);
  ForEachField(
      [&](const Field& f, auto& v) {
        if (which == Members::kCounters && !f.counter) return;
        const auto p = record_json_internal::Pointer(f.name);
        if (!j.contains(p)) {
          if (optional(f)) return;
          Fail("{}: missing key '{}'", where, f.name);
        }
        record_json_internal::Read(j[p], f, where, &v);
      },
      *r);
}

template <typename R>
void FromJson(const nlohmann::json& j, const std::string& where, R* r, Members which) {
  FromJson(j, where, r, which, [](const Field&) { return false; });
}

}  // namespace budvln::env
