#!/usr/bin/env bash
# The same shards on one machine with GNU parallel (or, without it, a plain shell loop), then merge.
#
#   EXPERIMENT=lion SHARDS=4 docs/cluster/parallel.sh
#
# Settings (environment variables):
#   EXPERIMENT  a name from `deictic list` or a config file (required)
#   SHARDS      how many shards (default 4)
#   OUT         where the shard folders go, OUT/NAME/I (default shards)
#   RESULTS     where the merged folder goes, RESULTS/NAME (default results)
#   EXTRA_ARGS  more arguments for each `deictic run`, e.g. "--runs 8 --trials 200"
#   DEICTIC     the program (default: this checkout's target/release/deictic, or
#               $CARGO_TARGET_DIR/release/deictic)
#   PARALLEL    none: the plain loop even where GNU parallel is installed
#   JOBS        the shards the plain loop runs at once (default: the cores)
set -euo pipefail
: "${EXPERIMENT:?set EXPERIMENT to a name from 'deictic list' or a config file}"
SHARDS="${SHARDS:-4}"
[[ "$SHARDS" =~ ^[1-9][0-9]*$ ]] || { echo "SHARDS=$SHARDS: must be a whole number, at least 1" >&2; exit 2; }
# The default program is this checkout's, wherever the script is run from.
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
DEICTIC="${DEICTIC:-${CARGO_TARGET_DIR:-$REPO/target}/release/deictic}"
command -v "$DEICTIC" >/dev/null || { echo "no program $DEICTIC: build it (cargo build --release) or set DEICTIC" >&2; exit 2; }
NAME="$(basename "$EXPERIMENT" .toml)"
BASE="${OUT:-shards}/$NAME"
mkdir -p "$BASE"
# GNU parallel only: moreutils ships another `parallel` without --halt.
if [[ "${PARALLEL:-}" != none ]] && parallel --version 2>/dev/null | grep -q "GNU parallel"; then
  seq 0 $((SHARDS - 1)) | parallel --halt now,fail=1 \
    "$DEICTIC" run "$EXPERIMENT" --shard {}/"$SHARDS" --threads 1 --quiet --out "$BASE"/{} ${EXTRA_ARGS:-} \
    || { echo "a shard failed (see above); not merging" >&2; exit 1; }
else
  JOBS="${JOBS:-$(nproc 2>/dev/null || echo 2)}"
  ((JOBS >= 1)) || { echo "JOBS=$JOBS: must be at least 1" >&2; exit 2; }
  pids=()
  # Any shard that fails stops the rest and the script, before the merge, as GNU parallel's
  # --halt now,fail=1 does. Waiting on the oldest shard (not `wait -n`) works in every bash.
  stop() {
    kill "${pids[@]}" 2>/dev/null || true
    wait 2>/dev/null || true
    echo "a shard failed (see above); not merging" >&2
    exit 1
  }
  oldest=0
  for ((i = 0; i < SHARDS; i++)); do
    if ((i - oldest >= JOBS)); then
      wait "${pids[oldest]}" || stop
      oldest=$((oldest + 1))
    fi
    "$DEICTIC" run "$EXPERIMENT" --shard "$i/$SHARDS" --threads 1 --quiet --out "$BASE/$i" ${EXTRA_ARGS:-} &
    pids+=($!)
  done
  for ((k = oldest; k < SHARDS; k++)); do
    wait "${pids[k]}" || stop
  done
fi
DIRS=()
for ((i = 0; i < SHARDS; i++)); do DIRS+=("$BASE/$i"); done
"$DEICTIC" merge "${DIRS[@]}" --out "${RESULTS:-results}/$NAME"
"$DEICTIC" report "${RESULTS:-results}/$NAME"
