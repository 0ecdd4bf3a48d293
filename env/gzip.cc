#include "env/gzip.h"

#include <zlib.h>

#include <fstream>
#include <sstream>

#include "core/error.h"

namespace budvln::env {
namespace {

constexpr int kGzipWindowBits = 15 + 16;  // deflate window 2^15, gzip wrapper
constexpr int kAutoWindowBits = 15 + 32;  // inflate: detect gzip or zlib
constexpr int kMemLevel = 8;
constexpr size_t kChunk = 1 << 16;

}  // namespace

std::string ReadGzipFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail("{}: cannot open", path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string compressed = buffer.str();
  z_stream z{};
  if (inflateInit2(&z, kAutoWindowBits) != Z_OK) Fail("{}: zlib inflateInit2 failed", path);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  z.avail_in = static_cast<uInt>(compressed.size());
  std::string out;
  char chunk[kChunk];
  while (true) {
    z.next_out = reinterpret_cast<Bytef*>(chunk);
    z.avail_out = kChunk;
    const int rc = inflate(&z, Z_NO_FLUSH);
    out.append(chunk, kChunk - z.avail_out);
    if (rc == Z_STREAM_END) {
      if (z.avail_in == 0) break;
      inflateReset(&z);  // another gzip member follows
      continue;
    }
    if (rc != Z_OK || (z.avail_in == 0 && z.avail_out != 0)) {
      const std::string msg = z.msg ? z.msg : "truncated or not gzip data";
      inflateEnd(&z);
      Fail("{}: not a valid gzip file ({})", path, msg);
    }
  }
  inflateEnd(&z);
  return out;
}

void WriteGzipFile(const std::string& path, const std::string& data) {
  z_stream z{};
  if (deflateInit2(&z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, kGzipWindowBits, kMemLevel,
                   Z_DEFAULT_STRATEGY) != Z_OK) {
    Fail("{}: zlib deflateInit2 failed", path);
  }
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  std::string out;
  char chunk[kChunk];
  int rc = Z_OK;
  do {
    z.next_out = reinterpret_cast<Bytef*>(chunk);
    z.avail_out = kChunk;
    rc = deflate(&z, Z_FINISH);
    out.append(chunk, kChunk - z.avail_out);
  } while (rc == Z_OK);
  deflateEnd(&z);
  if (rc != Z_STREAM_END) Fail("{}: zlib deflate failed", path);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(out.data(), static_cast<std::streamsize>(out.size()));
  f.close();
  if (!f) Fail("{}: cannot write", path);
}

}  // namespace budvln::env
