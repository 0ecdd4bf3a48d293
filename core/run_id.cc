#include "core/run_id.h"

#include <fmt/format.h>

#include <random>

namespace budvln {

RunId RunId::Random() {
  std::random_device device;
  const auto draw = [&] { return (uint64_t{device()} << 32) | device(); };
  RunId id;
  while (!id.valid()) id = {draw(), draw()};
  return id;
}

std::optional<RunId> RunId::Parse(std::string_view hex) {
  if (hex.size() != 32) return std::nullopt;
  RunId id;
  for (size_t i = 0; i < 32; ++i) {
    const char c = hex[i];
    uint64_t digit = 0;
    if (c >= '0' && c <= '9') {
      digit = c - '0';
    } else if (c >= 'a' && c <= 'f') {
      digit = c - 'a' + 10;
    } else if (c >= 'A' && c <= 'F') {
      digit = c - 'A' + 10;
    } else {
      return std::nullopt;
    }
    uint64_t& half = i < 16 ? id.hi : id.lo;
    half = (half << 4) | digit;
  }
  if (!id.valid()) return std::nullopt;
  return id;
}

std::string RunId::Hex() const { return fmt::format("{:016x}{:016x}", hi, lo); }

}  // namespace budvln
