// Tests over the records' field lists (ForEachField, core/records.h):
//
// MemberCount<T>() is how many members an aggregate struct has, counted by
// the compiler: the largest N for which T{x1, ..., xN} compiles, each x
// converting to any member type. The records' tests compare it with the
// number of members their field list visits, so a member added to a struct
// but not to its list fails a test.
//
// Works for aggregates without base classes whose members are not
// themselves constructible from a single value of every type (true of the
// records: numbers, enums, strings, std::array, std::vector and nested
// records).
#pragma once

#include <cstddef>
#include <optional>
#include <type_traits>
#include <utility>

#include "core/records.h"

namespace budvln::testing {

namespace internal {

template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};

// Converts to anything. Not to a std::optional itself: its converting
// constructor takes an AnyMember already, and two ways would be ambiguous.
struct AnyMember {
  template <typename T>
  requires(!IsOptional<T>::value) operator T()
      const;  // declared only: used in unevaluated contexts
};

template <typename T, size_t... I>
constexpr bool BracesWith(std::index_sequence<I...>) {
  return requires { T{(void(I), AnyMember{})...}; };
}

template <typename T, size_t N>
constexpr size_t CountMembers() {
  if constexpr (N > 0 && !BracesWith<T>(std::make_index_sequence<N>{})) {
    return N - 1;
  } else if constexpr (N >= 64) {
    return N;
  } else {
    return CountMembers<T, N + 1>();
  }
}

}  // namespace internal

template <typename T>
constexpr size_t MemberCount() {
  return internal::CountMembers<T, 0>();
}

// Whether every member of a and b is equal: records member by member over
// their field lists, optionals, maps and sequences element by element, the
// rest with == (records have no operator==).
template <typename T>
bool SameMembers(const T& a, const T& b) {
  if constexpr (requires { ForEachField([](const Field&, const auto&, const auto&) {}, a, b); }) {
    bool same = true;
    ForEachField(
        [&same](const Field&, const auto& x, const auto& y) { same = same && SameMembers(x, y); },
        a, b);
    return same;
  } else if constexpr (requires {
                         a.has_value();
                         *a;
                       }) {
    return a.has_value() == b.has_value() && (!a.has_value() || SameMembers(*a, *b));
  } else if constexpr (requires {
                         typename T::key_type;
                         typename T::mapped_type;
                       }) {
    if (a.size() != b.size()) return false;
    for (auto i = a.begin(), j = b.begin(); i != a.end(); ++i, ++j) {
      if (i->first != j->first || !SameMembers(i->second, j->second)) return false;
    }
    return true;
  } else if constexpr (requires {
                         a.size();
                         a[0];
                         typename T::value_type;
                       }) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i) {
      if (!SameMembers(a[i], b[i])) return false;
    }
    return true;
  } else {
    return a == b;
  }
}

}  // namespace budvln::testing
