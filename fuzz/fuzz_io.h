// Helpers of the file-based fuzz targets: the deserializers under test read
// files, so each input is written to a per-process scratch file first.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace budvln::fuzz {

// "/tmp/budvln_fuzz_<pid>_<name>": one per process and name, overwritten by
// every input.
inline std::string ScratchPath(const std::string& name) {
  return "/tmp/budvln_fuzz_" + std::to_string(::getpid()) + "_" + name;
}

inline void WriteScratch(const std::string& path, const uint8_t* data, size_t size) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return;
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
}

}  // namespace budvln::fuzz
