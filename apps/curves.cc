#include "apps/curves.h"

#include <cstdio>
#include <filesystem>
#include <string>

namespace budvln::apps {

namespace {

// `s` as one shell word.
std::string Quoted(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string WriteCurvesPng(const std::filesystem::path& run_dir) {
  const std::filesystem::path script =
      std::filesystem::path(BUDVLN_SOURCE_DIR) / "scripts" / "plot_run.py";
  if (!std::filesystem::exists(script)) return script.string() + " is missing";
  const std::string cmd =
      "/usr/bin/python3 " + Quoted(script.string()) + " " + Quoted(run_dir.string()) + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return "cannot start /usr/bin/python3";
  std::string out, last;
  char buf[512];
  while (std::fgets(buf, sizeof(buf), p) != nullptr) out += buf;
  const int status = pclose(p);
  if (status == 0) return "";
  while (!out.empty() && out.back() == '\n') out.pop_back();
  const size_t nl = out.rfind('\n');
  last = nl == std::string::npos ? out : out.substr(nl + 1);
  return "scripts/plot_run.py failed: " + (last.empty() ? std::string("no output") : last);
}

}  // namespace budvln::apps
