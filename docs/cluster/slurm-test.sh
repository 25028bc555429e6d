#!/usr/bin/env bash
# Tests the Slurm path of docs/cluster.md on a real, private, one-node Slurm started in a temporary folder.
#
#   docs/cluster/slurm-test.sh [--runs N] [--trials N] [--shards K]     (as root; or cargo xtask slurm-test)
#
# Installs Slurm and munge with apt-get when missing, starts munged, slurmctld and slurmd by hand (no
# systemd) with their config, state, spool and logs in a temporary folder, and waits for the node to be
# idle. Then, three times, it submits the array job and the dependent merge job with the two sbatch lines of
# docs/cluster.md (read from that file, with SHARDS and --array set to K shards) and checks that the
# merged trials.csv, summary.csv and config.toml are byte-identical to an unsharded `deictic run`:
#   1. lion with EXTRA_ARGS="--runs N --trials N" (default 8 x 200, 4 shards);
#   2. lion with EXTRA_ARGS="--runs 100K --trials 200", where one array task is paused (SIGSTOP) once it
#      has saved some of its runs and then requeued with `scontrol requeue`; the task must run again and
#      finish its shard while leaving the runs saved before the requeue untouched (same inode and mtime).
#      (slurm.conf says JobRequeue=0, so only a job that asks for --requeue can be requeued.)
# Then a third time with EXTRA_ARGS="--runs 0", which every array task refuses (exit code 2): the merge
# job must be cancelled (--kill-on-invalid-dep), not left pending.
# Every daemon it started is stopped by process id on exit, and the temporary folder is removed
# (kept if SLURM_TEST_KEEP=1). DEICTIC names a deictic binary to use instead of building one.
set -euo pipefail

RUNS=8
TRIALS=200
SHARDS=4
usage() { sed -n '4p' "$0" | sed 's/^#   //'; }
while (($#)); do
  case "$1" in
    --runs | --trials | --shards)
      [[ ${2:-} =~ ^[1-9][0-9]*$ ]] || { echo "error: $1 needs a positive integer" >&2; exit 2; }
      case "$1" in --runs) RUNS=$2 ;; --trials) TRIALS=$2 ;; --shards) SHARDS=$2 ;; esac
      shift 2 ;;
    -h | --help) echo "usage: $(usage)"; exit 0 ;;
    *) echo "error: unknown option $1; usage: $(usage)" >&2; exit 2 ;;
  esac
done
((SHARDS <= RUNS)) || { echo "error: --shards $SHARDS is more than --runs $RUNS" >&2; exit 2; }
# The requeue phase: 100 runs a shard (a few tenths of a second each), so that a task can be caught
# with some runs saved and others not.
REQUEUE_RUNS=$((100 * SHARDS))
REQUEUE_TRIALS=200
TIMEOUT="${SLURM_TEST_TIMEOUT:-180}" # seconds for each phase's jobs to finish

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$REPO"
export PATH="$PATH:/usr/sbin:/sbin"
START=$SECONDS
CHECKS=()
say() { printf 'slurm-test [%3d s]: %s\n' "$((SECONDS - START))" "$*"; }
ok() { CHECKS+=("ok   $*"); say "ok: $*"; }
fail() { CHECKS+=("FAIL $*"); say "FAIL: $*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || fail "run as root: it installs packages and starts slurmd as root"
T="$(mktemp -d /tmp/deictic-slurm-test.XXXXXX)" # short: munge's and slurmd's sockets live here
mkdir -p "$T/etc" "$T/log" "$T/state" "$T/spool" "$T/munge"
export SLURM_CONF="$T/etc/slurm.conf"
DAEMONS=() # "name pid", in start order
JOB_IDS=()

# Stops what was started, in reverse order, by process id; then anything still running with this
# test's SLURM_CONF in its environment (slurmstepd, job processes) is a leak: killed, and a failure.
cleanup() {
  local status=$1 i name pid left=() p envs
  set +e
  if ((${#JOB_IDS[@]})) && [ -n "${CTLD_PID:-}" ] && kill -0 "$CTLD_PID" 2>/dev/null; then
    scancel "${JOB_IDS[@]}" 2>/dev/null
    for ((i = 0; i < 100; i++)); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  for ((i = ${#DAEMONS[@]} - 1; i >= 0; i--)); do
    read -r name pid <<<"${DAEMONS[i]}"
    kill -TERM "$pid" 2>/dev/null || continue
    for ((j = 0; j < 50; j++)); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    if kill -0 "$pid" 2>/dev/null; then
      say "$name (pid $pid) ignored SIGTERM; killing it"
      kill -KILL "$pid" 2>/dev/null
    fi
    wait "$pid" 2>/dev/null
  done
  for p in /proc/[0-9]*; do
    p=${p#/proc/}
    [ "$p" = "$$" ] && continue
    mapfile -d '' -t envs 2>/dev/null <"/proc/$p/environ" || continue
    for e in "${envs[@]}"; do
      if [ "$e" = "SLURM_CONF=$SLURM_CONF" ]; then
        left+=("$p")
        kill -KILL "$p" 2>/dev/null
        break
      fi
    done
  done
  # A stopped job's slurmstepd can outlive the daemons for a moment, and as a zombie its environ
  # is unreadable (the scan above skips it): wait up to 10 s for every slurmstepd to be gone.
  local steps=()
  for ((i = 0; i < 50; i++)); do
    steps=()
    for p in /proc/[0-9]*; do
      [ "$(cat "$p/comm" 2>/dev/null)" = slurmstepd ] && steps+=("${p#/proc/}")
    done
    ((${#steps[@]})) || break
    sleep 0.2
  done
  if ((${#steps[@]})); then
    kill -KILL "${steps[@]}" 2>/dev/null
    left+=("${steps[@]/%/ (slurmstepd)}")
  fi
  if ((${#left[@]})); then
    CHECKS+=("FAIL processes left running after the daemons stopped (killed): ${left[*]}")
    status=1
  elif ((${#DAEMONS[@]})); then
    CHECKS+=("ok   every daemon stopped, no process left running")
  fi
  if ((status != 0)); then
    for f in "$T"/log/*.out "$T"/log/*.log "$T"/*/slurm-*.out; do
      [ -s "$f" ] || continue
      echo "----- last lines of $f"
      tail -n 15 "$f"
    done
  fi
  if [ "${SLURM_TEST_KEEP:-0}" = 1 ]; then say "kept $T"; else rm -rf "$T"; fi
  echo
  echo "slurm-test summary:"
  printf '  %s\n' "${CHECKS[@]}"
  if ((status == 0)); then
    echo "slurm-test: PASS in $((SECONDS - START)) s"
  else
    echo "slurm-test: FAIL (exit $status) after $((SECONDS - START)) s"
  fi
  return "$status"
}
trap 'cleanup "$?"; exit "$?"' EXIT
trap 'exit 130' INT TERM

# --- Slurm and munge from the distribution's packages ---
missing=()
command -v slurmctld >/dev/null || missing+=(slurmctld)
command -v slurmd >/dev/null || missing+=(slurmd)
command -v sbatch >/dev/null || missing+=(slurm-client)
command -v munged >/dev/null || missing+=(munge)
if ((${#missing[@]})); then
  say "installing ${missing[*]} with apt-get"
  export DEBIAN_FRONTEND=noninteractive
  { apt-get update -q && apt-get install -y -q --no-install-recommends "${missing[@]}"; } \
    >"$T/log/apt.out" 2>&1 || { tail -n 20 "$T/log/apt.out" >&2; fail "apt-get install ${missing[*]}"; }
fi
ok "installed: $(dpkg-query -W -f '${Package} ${Version}\n' slurmctld slurmd slurm-client munge 2>/dev/null | paste -sd, | sed 's/,/, /g')"

# --- The deictic binary ---
if [ -n "${DEICTIC:-}" ]; then
  BIN="$(realpath "$DEICTIC")"
else
  "${CARGO:-cargo}" build --release -q --bin deictic
  BIN="$(realpath "${CARGO_TARGET_DIR:-target}/release/deictic")"
fi
[ -x "$BIN" ] || fail "no deictic binary at $BIN"
unset DEICTIC OUT RESULTS EXTRA_ARGS # the jobs use the scripts' defaults

# --- munged, with its own key and socket ---
mkdir -m 700 "$T/munge-key"
chmod 755 "$T/munge"
KEY="$T/munge-key/munge.key"
SOCKET="$T/munge/munged.socket"
if command -v mungekey >/dev/null; then
  mungekey --create --keyfile="$KEY" 2>"$T/log/mungekey.out" || fail "mungekey --create"
else # munge before 0.5.14
  (umask 077 && dd if=/dev/urandom of="$KEY" bs=1024 count=1 2>/dev/null) || fail "no munge key"
fi
munged -F --force --socket="$SOCKET" --key-file="$KEY" --pid-file="$T/munge/munged.pid" \
  --log-file="$T/log/munged.log" --seed-file="$T/munge/munged.seed" >"$T/log/munged.out" 2>&1 &
DAEMONS+=("munged $!")
for ((i = 0; ; i++)); do
  munge -n -S "$SOCKET" 2>/dev/null | unmunge -S "$SOCKET" >/dev/null 2>&1 && break
  ((i < 100)) || fail "munged did not answer on $SOCKET"
  sleep 0.1
done
ok "munged answers on its own socket"

# --- slurm.conf for one node, this host, on random ports ---
NODE="$(uname -n)"
NODE="${NODE%%.*}" # the short host name
PORT=$((20000 + RANDOM % 20000))
CRED_EXPIRE=5
cat >"$SLURM_CONF" <<EOF
# One-node Slurm for docs/cluster/slurm-test.sh: no systemd, no cgroups, no accounting.
ClusterName=deictictest
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
AuthType=auth/munge
CredType=cred/munge
# cred_expire: how long a requeued job waits before it starts again (120 s by default).
AuthInfo=socket=$SOCKET,cred_expire=$CRED_EXPIRE
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/state/slurmctld.pid
SlurmdPidFile=$T/spool/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
# Look at pending jobs every second, not every minute: a requeued task is eligible again after
# cred_expire, with no event to wake the scheduler.
SchedulerParameters=sched_interval=1
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
# Batch jobs are not requeueable unless they ask (slurm-array.sh does, with --requeue).
JobRequeue=0
KillWait=2
MinJobAge=600
# The scripts ask for 2 CPUs and up to 4G; the node says it has them whatever this machine has.
SlurmdParameters=config_overrides
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=2 RealMemory=4096 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -f "$SLURM_CONF" >"$T/log/slurmctld.out" 2>&1 &
CTLD_PID=$!
DAEMONS+=("slurmctld $CTLD_PID")
slurmd -D -N "$NODE" -f "$SLURM_CONF" >"$T/log/slurmd.out" 2>&1 &
DAEMONS+=("slurmd $!")
for ((i = 0; ; i++)); do
  state="$(sinfo -h -n "$NODE" -o %T 2>/dev/null || true)"
  [ "$state" = idle ] && break
  for d in "${DAEMONS[@]}"; do
    kill -0 "${d#* }" 2>/dev/null || fail "${d% *} exited (see its log below)"
  done
  ((i < 120)) || fail "node $NODE not idle after 60 s (sinfo: ${state:-nothing})"
  sleep 0.5
done
ok "slurmctld and slurmd up; sinfo shows $NODE idle"

# --- The documented commands, from docs/cluster.md ---
mapfile -t DOC < <(awk '/^```/ { code = !code; next } code && /sbatch / { print }' docs/cluster.md)
((${#DOC[@]} == 2)) || fail "docs/cluster.md should show 2 sbatch lines, shows ${#DOC[@]}"
for ((i = 0; i < 2; i++)); do
  DOC[i]="$(sed -E "s/SHARDS=[0-9]+/SHARDS=$SHARDS/g; s/--array=0-[0-9]+/--array=0-$((SHARDS - 1))/g" <<<"${DOC[i]}")"
done
# shellcheck disable=SC2016 # the literal text of the docs, $ and all
[[ ${DOC[0]} == 'jid=$('*"EXPERIMENT=lion SHARDS=$SHARDS sbatch"*"--array=0-$((SHARDS - 1)) "*slurm-array.sh* ]] \
  || fail "docs/cluster.md's array line is not the expected form: ${DOC[0]}"
# shellcheck disable=SC2016
[[ ${DOC[1]} == *"EXPERIMENT=lion SHARDS=$SHARDS sbatch"*'afterok:$jid'*slurm-merge.sh* ]] \
  || fail "docs/cluster.md's merge line is not the expected form: ${DOC[1]}"
say "submitting, as docs/cluster.md shows:"
printf '    %s\n' "${DOC[@]}"

# The runs of shard $1 out of $RUNS_NOW runs.
shard_runs() { echo $(((RUNS_NOW - $1 + SHARDS - 1) / SHARDS)); }

# The pid of the deictic of array task $2 of job $1, if it runs (bash builtins only: this polls).
task_pid() {
  local p a cmd envs job
  for p in /proc/[0-9]*; do
    mapfile -d '' -t cmd 2>/dev/null <"$p/cmdline" || continue
    [[ ${cmd[0]:-} == */deictic && " ${cmd[*]} " == *" --shard $2/$SHARDS "* ]] || continue
    mapfile -d '' -t envs 2>/dev/null <"$p/environ" || continue
    job=0
    for a in "${envs[@]}"; do [ "$a" = "SLURM_ARRAY_JOB_ID=$1" ] && job=1; done
    if ((job)); then echo "${p#/proc/}"; return 0; fi
  done
  return 1
}

# Whether process $1 is stopped.
stopped() {
  local line
  while read -r line; do [[ $line == State:*T* ]] && return 0; done 2>/dev/null <"/proc/$1/status"
  return 1
}

# Name, inode and mtime of each saved run of shard folder $1.
chunk_stats() { (cd "$1/runs" && find . -maxdepth 1 -name 'run-*.csv' -printf '%f %i %T@\n' | sort); }

# Pauses one array task of job $1 once it has saved some but not all of its runs, and requeues it.
# Slurm starts it again after cred_expire seconds (CRED_EXPIRE in slurm.conf).
requeue_one() {
  local jid=$1 deadline=$((SECONDS + TIMEOUT)) i dir pid n want chunks finished
  shopt -s nullglob
  while ((SECONDS < deadline)); do
    finished=0
    for ((i = 0; i < SHARDS; i++)); do
      dir="$WORK/shards/lion/$i"
      if [ -e "$dir/shard.json" ]; then
        finished=$((finished + 1))
        continue
      fi
      chunks=("$dir"/runs/run-*.csv)
      ((${#chunks[@]} >= 1)) || continue
      pid="$(task_pid "$jid" "$i")" || continue
      kill -STOP "$pid" 2>/dev/null || continue
      sleep 0.2 # a stopped process writes nothing; let any rename in flight land
      stopped "$pid" || fail "task ${jid}_$i (pid $pid) did not stop on SIGSTOP"
      chunks=("$dir"/runs/run-*.csv)
      want="$(shard_runs "$i")"
      n=${#chunks[@]}
      if [ -e "$dir/shard.json" ] || ((n >= want)); then
        kill -CONT "$pid" 2>/dev/null
        continue
      fi
      chunk_stats "$dir" >"$T/requeued-before"
      REQUEUED=$i
      say "task ${jid}_$i paused (pid $pid) with $n of its $want runs saved; scontrol requeue ${jid}_$i"
      scontrol requeue "${jid}_$i" || fail "scontrol requeue ${jid}_$i refused (does slurm-array.sh ask for --requeue?)"
      shopt -u nullglob
      return 0
    done
    ((finished < SHARDS)) || break
    sleep 0.02
  done
  fail "no array task of job $jid could be caught with some but not all of its runs saved"
}

# Runs one phase in its own working folder (a stand-in for the repository on a shared filesystem:
# docs/ and target/release/deictic): the unsharded reference, the documented submissions, the wait,
# the job states and the byte comparison. $1 phase name, $2 runs, $3 trials, $4 requeue (0/1).
phase() {
  local name=$1 requeue=$4 jid mjid merge_out f lines deadline records
  RUNS_NOW=$2
  local extra="--runs $2 --trials $3"
  WORK="$T/$name"
  mkdir -p "$WORK/target/release"
  ln -s "$REPO/docs" "$WORK/docs"
  ln -s "$BIN" "$WORK/target/release/deictic"
  say "$name: unsharded reference: deictic run lion $extra"
  # shellcheck disable=SC2086 # $extra is split into words on purpose
  "$BIN" run lion $extra --quiet --out "$T/reference-$name/lion" 2>"$T/log/reference-$name.out" \
    || fail "$name: the unsharded deictic run failed"
  cd "$WORK"
  export EXTRA_ARGS="$extra"
  eval "${DOC[0]}" || fail "$name: the documented array submission failed"
  unset EXTRA_ARGS # docs/cluster.md: overrides go to the array script only
  [[ ${jid:-} =~ ^[0-9]+$ ]] || fail "$name: sbatch --parsable gave no job id: ${jid:-}"
  JOB_IDS+=("$jid")
  merge_out="$(eval "${DOC[1]}")" || fail "$name: the documented merge submission failed"
  mjid="${merge_out##* }"
  [[ $merge_out == "Submitted batch job "* && $mjid =~ ^[0-9]+$ ]] || fail "$name: sbatch said: $merge_out"
  JOB_IDS+=("$mjid")
  say "$name: array job $jid ($SHARDS tasks, EXTRA_ARGS=\"$extra\"), merge job $mjid"
  if ((requeue)); then requeue_one "$jid"; fi
  deadline=$((SECONDS + TIMEOUT))
  while [ -n "$(squeue -h -j "$jid,$mjid" -o %i 2>/dev/null)" ]; do
    # A failed array task leaves the merge pending for ever (DependencyNeverSatisfied): stop there.
    [ "$(squeue -h -j "$mjid" -o %r 2>/dev/null)" = DependencyNeverSatisfied ] && break
    ((SECONDS < deadline)) || fail "$name: jobs $jid and $mjid not done after $TIMEOUT s"
    sleep 0.5
  done
  records="$(scontrol -o show job "$jid")"
  lines="$(grep -c "JobState=COMPLETED .*ExitCode=0:0" <<<"$records" || true)"
  ((lines == SHARDS)) || fail "$name: $lines of $SHARDS array tasks completed with exit code 0:
$(sed -E 's/.* ArrayTaskId=([^ ]*) .* JobState=([^ ]*) .* ExitCode=([^ ]*) .*/task \1 \2 exit \3/' <<<"$records" | paste -sd';')"
  scontrol -o show job "$mjid" | grep -q "JobState=COMPLETED .*ExitCode=0:0" \
    || fail "$name: merge job $mjid did not complete: $(scontrol -o show job "$mjid" | grep -o 'JobState=[^ ]*\|Reason=[^ ]*' | paste -sd' ')"
  ok "$name: $SHARDS array tasks and the merge job completed with exit code 0"
  [ -s results/lion/report.md ] || fail "$name: the merge job wrote no results/lion/report.md"
  lines="$(wc -l <results/lion/trials.csv)"
  ((lines == RUNS_NOW * $3 + 1)) || fail "$name: merged trials.csv has $lines lines, not $((RUNS_NOW * $3 + 1))"
  for f in trials.csv summary.csv config.toml; do
    cmp "results/lion/$f" "$T/reference-$name/lion/$f" \
      || fail "$name: merged $f differs from the unsharded run's"
  done
  ok "$name: merged trials.csv ($lines lines), summary.csv, config.toml byte-identical to the unsharded run"
  if ((requeue)); then check_resume "$jid"; fi
  cd "$REPO"
}

# The documented lines with an override every array task refuses (--runs 0, exit code 2): the tasks
# fail and the merge job is cancelled, not left pending.
failed_array() {
  local jid mjid merge_out deadline state
  WORK="$T/failed"
  mkdir -p "$WORK/target/release"
  ln -s "$REPO/docs" "$WORK/docs"
  ln -s "$BIN" "$WORK/target/release/deictic"
  cd "$WORK"
  export EXTRA_ARGS="--runs 0"
  eval "${DOC[0]}" || fail "failed: the documented array submission failed"
  unset EXTRA_ARGS
  [[ ${jid:-} =~ ^[0-9]+$ ]] || fail "failed: sbatch --parsable gave no job id: ${jid:-}"
  JOB_IDS+=("$jid")
  merge_out="$(eval "${DOC[1]}")" || fail "failed: the documented merge submission failed"
  mjid="${merge_out##* }"
  [[ $mjid =~ ^[0-9]+$ ]] || fail "failed: sbatch said: $merge_out"
  JOB_IDS+=("$mjid")
  say "failed: array job $jid with EXTRA_ARGS=\"--runs 0\", merge job $mjid"
  deadline=$((SECONDS + TIMEOUT))
  local stuck=0 # seconds x 2 the merge job has waited on a dependency that can never be met
  while [ -n "$(squeue -h -j "$jid,$mjid" -o %i 2>/dev/null)" ]; do
    ((SECONDS < deadline)) || fail "failed: jobs $jid and $mjid still queued after $TIMEOUT s: $(squeue -h -j "$mjid" -o '%T %r' 2>/dev/null)"
    if [ "$(squeue -h -j "$mjid" -o %r 2>/dev/null)" = DependencyNeverSatisfied ]; then
      # Slurm cancels such a job at its next scheduling pass when it asked to be; 10 s is plenty.
      ((++stuck < 20)) || fail "failed: merge job $mjid left pending (DependencyNeverSatisfied) after its array failed; does the merge line pass --kill-on-invalid-dep=yes?"
    fi
    sleep 0.5
  done
  state="$(scontrol -o show job "$mjid" | grep -o 'JobState=[^ ]*')"
  [ "$state" = JobState=CANCELLED ] || fail "failed: merge job $mjid ended $state, not cancelled"
  [ ! -e results/lion ] || fail "failed: a merge ran and wrote results/lion"
  grep -q "runs" "slurm-${jid}_0.out" || fail "failed: task 0's log does not say what was wrong with --runs 0"
  ok "failed array: every task refused --runs 0, and the merge job was cancelled, not left pending"
  cd "$REPO"
}

# The requeued task ran twice, and its second run kept the runs saved before the requeue and added
# the rest.
check_resume() {
  local jid=$1 i=$REQUEUED dir record before after log rewritten
  dir="$WORK/shards/lion/$i"
  record="$(scontrol -o show job "${jid}_$i")"
  [[ $record == *" Requeue=1 Restarts=1 "* ]] || fail "requeue: task ${jid}_$i was not restarted once: $(grep -o 'Requeue=[^ ]* Restarts=[^ ]*' <<<"$record")"
  log="$WORK/slurm-${jid}_$i.out"
  awk -v saved="shard $i/$SHARDS saved" '/DUE TO JOB REQUEUE/ { r = 1 } r && index($0, saved) { ok = 1 }
    END { exit !ok }' "$log" || fail "requeue: $log does not show the requeue and then the shard saved"
  chunk_stats "$dir" >"$T/requeued-after"
  before=$(wc -l <"$T/requeued-before")
  after=$(wc -l <"$T/requeued-after")
  ((after == $(shard_runs "$i") && before >= 1 && before < after)) || fail "requeue: shard $i has $after runs saved (had $before)"
  rewritten="$(comm -23 "$T/requeued-before" "$T/requeued-after")"
  [ -z "$rewritten" ] || fail "requeue: runs saved before the requeue were written again: $(head -3 <<<"$rewritten" | paste -sd' ')"
  ok "requeue: task ${jid}_$i restarted once; it kept the $before runs saved before the requeue (same inode and mtime) and saved the other $((after - before))"
}

phase plain "$RUNS" "$TRIALS" 0
phase requeue "$REQUEUE_RUNS" "$REQUEUE_TRIALS" 1
failed_array
