#!/usr/bin/env bash
# Merges the shards written by slurm-array.sh into results/NAME and draws its figures.
#
# Settings: EXPERIMENT, SHARDS, OUT and DEICTIC as for slurm-array.sh; RESULTS, where the merged
# folder goes, RESULTS/NAME (default results).
#SBATCH --job-name=deictic-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=00:30:00
set -euo pipefail
: "${EXPERIMENT:?set EXPERIMENT as for slurm-array.sh}"
: "${SHARDS:?set SHARDS as for slurm-array.sh}"
DEICTIC="${DEICTIC:-target/release/deictic}"
command -v "$DEICTIC" >/dev/null || { echo "no program $DEICTIC in $(pwd): build it (cargo build --release -p deictic-cli), submit from the repository's root, or set DEICTIC" >&2; exit 2; }
NAME="$(basename "$EXPERIMENT" .toml)"
DIRS=()
for ((i = 0; i < SHARDS; i++)); do DIRS+=("${OUT:-shards}/$NAME/$i"); done
"$DEICTIC" merge "${DIRS[@]}" --out "${RESULTS:-results}/$NAME"
"$DEICTIC" report "${RESULTS:-results}/$NAME"
