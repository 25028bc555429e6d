#!/usr/bin/env bash
# One shard of a deictic experiment per Slurm array task; a dependent job merges them.
#
# Submit it and the merge job (docs/cluster/slurm-merge.sh) with the two sbatch lines of
# docs/cluster.md, "Slurm: one shard per array task" (the ones `cargo xtask slurm-test` runs), from the
# repository's root on a shared filesystem: the paths below are relative to it.
# Each task runs the runs r with r % SHARDS == SLURM_ARRAY_TASK_ID into shards/NAME/I. A task that
# is preempted or killed can simply be requeued: it resumes from the runs it already saved, and its
# log (slurm-JOB_TASK.out) keeps what each attempt wrote.
#
# Settings (environment variables; give the merge job the same EXPERIMENT, SHARDS, OUT and DEICTIC):
#   EXPERIMENT  a name from `deictic list` or a config file (required)
#   SHARDS      the number of array tasks (required)
#   OUT         where the shard folders go, OUT/NAME/I (default shards); a second campaign of the
#               same experiment (another seed, say) needs its own, e.g. OUT=shards-s7
#   EXTRA_ARGS  more arguments for each `deictic run`, e.g. "--seed 7" or "--runs 2000"
#   DEICTIC     the program (default target/release/deictic); every shard and the merge must
#               use the same build (a shard saved by other code is refused)
#SBATCH --job-name=deictic-shard
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail
: "${EXPERIMENT:?set EXPERIMENT to a name from 'deictic list' or a config file}"
: "${SHARDS:?set SHARDS to the number of array tasks}"
: "${SLURM_ARRAY_TASK_ID:?run this as a Slurm array job (sbatch --array=0-N)}"
DEICTIC="${DEICTIC:-target/release/deictic}"
command -v "$DEICTIC" >/dev/null || { echo "no program $DEICTIC in $(pwd): build it (cargo build --release -p deictic-cli), submit from the repository's root, or set DEICTIC" >&2; exit 2; }
NAME="$(basename "$EXPERIMENT" .toml)"
OUT="${OUT:-shards}/$NAME/$SLURM_ARRAY_TASK_ID"
mkdir -p "$(dirname "$OUT")"
# shellcheck disable=SC2086 # EXTRA_ARGS is split into words on purpose
"$DEICTIC" run "$EXPERIMENT" --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet --out "$OUT" ${EXTRA_ARGS:-}
