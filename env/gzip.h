// Whole-file gzip I/O with zlib. Output is deterministic (no file name, mtime
// 0), so the same bytes always compress to the same file.
//
// Thread safety: reentrant. Errors: budvln::Error naming the file.
#pragma once

#include <string>

namespace budvln::env {

// The decompressed contents of a gzip file (several members are concatenated).
std::string ReadGzipFile(const std::string& path);
// Writes `data` gzip-compressed to `path`.
void WriteGzipFile(const std::string& path, const std::string& data);

}  // namespace budvln::env
