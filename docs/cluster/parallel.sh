#!/usr/bin/env bash
# The same shards on one machine with GNU parallel (or, without it, a plain shell loop), then merge.
#
#   EXPERIMENT=lion SHARDS=4 docs/cluster/parallel.sh
set -euo pipefail
: "${EXPERIMENT:?set EXPERIMENT to a name from 'deictic list' or a config file}"
SHARDS="${SHARDS:-4}"
DEICTIC="${DEICTIC:-target/release/deictic}"
NAME="$(basename "$EXPERIMENT" .toml)"
BASE="${OUT:-shards}/$NAME"
mkdir -p "$BASE"
if command -v parallel >/dev/null; then
  seq 0 $((SHARDS - 1)) | parallel --halt now,fail=1 \
    "$DEICTIC" run "$EXPERIMENT" --shard {}/"$SHARDS" --threads 1 --quiet --out "$BASE"/{} ${EXTRA_ARGS:-}
else
  for ((i = 0; i < SHARDS; i++)); do
    "$DEICTIC" run "$EXPERIMENT" --shard "$i/$SHARDS" --threads 1 --quiet --out "$BASE/$i" ${EXTRA_ARGS:-} &
  done
  wait
fi
DIRS=()
for ((i = 0; i < SHARDS; i++)); do DIRS+=("$BASE/$i"); done
"$DEICTIC" merge "${DIRS[@]}" --out "${RESULTS:-results}/$NAME"
"$DEICTIC" report "${RESULTS:-results}/$NAME"
