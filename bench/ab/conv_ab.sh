#!/usr/bin/env bash
# Paired timing of model/conv.cc against an earlier revision's, in one
# process (see conv_ab.cc): builds the revision's conv.cc with its public
# functions renamed *Old next to the build's current one, links both with
# the build's model library and runs the comparison.
#
#   bench/ab/conv_ab.sh REV [BUILD_DIR=build/release] [REPETITIONS=300] [IMAGES=16]
#
# The build must be current (./scripts/build); needs only g++ and the
# project's Debian packages.
set -euo pipefail
cd "$(dirname "$0")/../.."
rev=${1:?usage: bench/ab/conv_ab.sh REV [BUILD_DIR] [REPETITIONS] [IMAGES]}
build=${2:-build/release}
reps=${3:-300}
images=${4:-16}
[[ -f $build/compile_commands.json ]] || { echo "conv_ab: $build/compile_commands.json missing: run ./scripts/build" >&2; exit 1; }
old_src=$(git show "$rev:model/conv.cc") || { echo "conv_ab: no model/conv.cc at $rev" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The compile flags of model/conv.cc in this build (include roots, -O3,
# -march=native, ...), without its output and input.
flags=$(/usr/bin/python3 - "$build/compile_commands.json" <<'PY'
import json, shlex, sys
for entry in json.load(open(sys.argv[1])):
    if entry["file"].endswith("/model/conv.cc"):
        args = shlex.split(entry["command"])[1:]
        keep, skip = [], False
        for a in args:
            if skip:
                skip = False
            elif a in ("-o", "-c"):
                skip = True
            else:
                keep.append(a)
        print(" ".join(shlex.quote(a) for a in keep))
        break
else:
    sys.exit("conv_ab: model/conv.cc is not in " + sys.argv[1])
PY
)

# The old file with its public functions renamed, declared before use (the
# current header declares only the current names). Revisions before the
# caller's Workspace (model/workspace.h) took none: `ws` is then left out.
if printf '%s\n' "$old_src" | grep -q 'Workspace<T>\* ws'; then
  old_ws=1 ws='Workspace<T>*, '
else
  old_ws=0 ws=''
fi
{
  printf '%s\n' "$old_src" | sed -n '1,/#include "model\/layers.h"/p'
  cat <<DECL
namespace budvln::model {
template <typename T> void Conv2dForwardOld(const Threads&, ${ws}const ConvShape&, int, const T*, const T*, const T*, T*, bool);
template <typename T> bool ConvForwardIsDirectOld(const ConvShape&);
template <typename T> void Conv2dForwardIm2ColOld(const Threads&, ${ws}const ConvShape&, int, const T*, const T*, const T*, T*, bool);
template <typename T> void Conv2dBackwardOld(const Threads&, ${ws}const ConvShape&, int, const T*, const T*, const T*, T*, T*, T*, T*, bool);
}  // namespace budvln::model
DECL
  printf '%s\n' "$old_src" | sed '1,/#include "model\/layers.h"/d'
} | sed -E 's/\b(Conv2dForwardIm2Col|Conv2dForward|Conv2dBackward|ConvForwardIsDirect)\b/\1Old/g' >"$work/conv_old.cc"

eval "g++ $flags -Wno-error -c $work/conv_old.cc -o $work/conv_old.o"
eval "g++ $flags -DBUDVLN_OLD_TAKES_WORKSPACE=$old_ws -c bench/ab/conv_ab.cc -o $work/conv_ab.o"
g++ "$work/conv_ab.o" "$work/conv_old.o" "$build/model/libbudvln_model.a" \
  "$build/core/libbudvln_core.a" -lopenblas -ltbb -lspdlog -lfmt -pthread -o "$work/conv_ab"
echo "conv_ab: $(git rev-parse --short "$rev") (old) vs the build in $build (new, $(git rev-parse --short HEAD)$(git diff --quiet -- model/conv.cc || echo ' + uncommitted conv.cc')), $reps repetitions of $images images"
"$work/conv_ab" "$reps" "$images"
