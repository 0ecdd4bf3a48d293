// Writes generated splits in the R2R_VLNCE_v1-3 file format (REFERENCE.md
// "Dataset files"): <dir>/<split>/<split>.json.gz with the episodes and the
// instruction_vocab, and <dir>/<split>/<split>_gt.json.gz with the oracle's
// actions and locations. Output is deterministic: JSON keys are sorted,
// numbers are written in their shortest round-trip form and the gzip header
// carries no time stamp, so equal inputs give byte-identical files.
//
// (A small writer of the generator's own: env/ has no dataset writer yet.)
//
// Thread safety: reentrant. Errors: a file that cannot be written throws
// budvln::Error naming it.
#pragma once

#include <string>
#include <vector>

#include "core/records.h"
#include "env/gen/vocab.h"

namespace budvln::env::gen {

void WriteSplitFiles(const std::string& dir, const std::string& split,
                     const std::vector<Episode>& episodes, const Vocab& vocab);

// Writes `text` gzip-compressed to `path` (atomically: temporary file, rename).
void WriteGzip(const std::string& path, const std::string& text);

}  // namespace budvln::env::gen
