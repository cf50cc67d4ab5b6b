#!/usr/bin/env bash
# A real Slurm on this one machine: runs scripts/slurm/submit.sh (a 4-task job array of
# campaign.sbatch plus the dependent merge.sbatch) and checks the result.
#
#   scripts/test-slurm.sh [--smoke] [--keep]
#
#   (default)  the real campaign scripts/slurm/test-campaign.toml: 4 shards through Slurm, merged,
#              compared with a single-process `hauv campaign` of the same file (runs.csv,
#              runs.parquet and campaign.json identical, wall-clock fields aside;
#              scripts/slurm/compare-campaign.py)
#   --smoke    the same Slurm jobs with a stand-in for the hauv binary that records the arguments
#              each task received; checks the shard/threads/out arguments of every task and that
#              the merge saw every shard in order (tests the daemons and the sbatch scripts
#              without the campaign command)
#              (TEST_SLURM_SMOKE_FAIL_SHARD=K makes the stand-in fail on shard K: then this script must
#              fail in stage 'jobs', exit 16, which checks the failure detection)
#   --keep     keep the temporary directory (configuration, logs, outputs) and print its path
#
# What it does: installs the Debian packages slurm-wlm and munge if they are missing (apt-get,
# needs root); makes a temporary directory with a fresh munge key (never /etc/munge/munge.key),
# a munged on a private socket, and a slurm.conf of one node `localhost` (127.0.0.1, the CPUs of
# nproc, free ports, proctrack/linuxproc, task/none, no cgroups, no accounting database,
# CommunicationParameters=NoCtldInAddrAny,NoInAddrAny so the daemons listen on loopback only); starts munged,
# slurmctld and slurmd in the foreground as children of this script, points the client commands
# at the configuration with SLURM_CONF, waits for the node to be idle, submits, waits for the jobs,
# checks them, and on exit (pass or fail) cancels its jobs, stops the three daemons (SIGTERM, then
# SIGKILL after 15 s) and removes the directory. The system's Slurm/munge configuration and services
# are not touched.
#
# Every wait has a limit: munged 15 s, slurmctld 30 s, the node 60 s, the jobs
# $TEST_SLURM_JOB_TIMEOUT s (default 240).
# Environment: HAUV (the hauv binary; default: target/release/hauv of this repository, after a
# `cargo build --release`, which is a no-op when it is up to date).
#
# Exit status: 0 pass; 2 usage; 10 install; 11 hauv binary/build; 12 munged; 13 slurmctld;
# 14 slurmd/node; 15 submit; 16 jobs; 17 single-process reference run; 18 comparison;
# 19 cleanup (a daemon did not stop). The failing stage is named on stderr.
set -Eeuo pipefail

mode=campaign
keep=0
for arg in "$@"; do
  case "$arg" in
    --smoke) mode=smoke ;;
    --keep) keep=1 ;;
    -h | --help)
      sed -n '2,/^set -Eeuo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    *)
      echo "test-slurm: usage: scripts/test-slurm.sh [--smoke] [--keep] (unknown argument '$arg')" >&2
      exit 2
      ;;
  esac
done

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
shards=4
job_timeout="${TEST_SLURM_JOB_TIMEOUT:-240}"
[[ "$job_timeout" =~ ^[1-9][0-9]*$ ]] || {
  echo "test-slurm: TEST_SLURM_JOB_TIMEOUT=$job_timeout is not a positive integer" >&2
  exit 2
}

stage=setup
stage_code=2
t_start=$SECONDS
tmp=""
munged_pid=""
slurmctld_pid=""
slurmd_pid=""
job_ids=()
stepd_before=""

log() { echo "test-slurm: [$((SECONDS - t_start)) s] $*" >&2; }

enter() {
  stage="$1"
  stage_code="$2"
  log "== $stage"
}

fail() {
  echo "test-slurm: FAIL in stage '$stage': $*" >&2
  exit "$stage_code"
}

on_err() {
  # In a subshell (command substitution) only leave it; the main shell reports the failure.
  [[ "$BASHPID" == "$$" ]] || exit 1
  echo "test-slurm: FAIL in stage '$stage': command failed (line $1, status $2)" >&2
  exit "$stage_code"
}
trap 'on_err $LINENO $?' ERR

# wait_until SECONDS WHAT CMD...: poll CMD every 0.5 s until it succeeds, or fail after SECONDS.
wait_until() {
  local limit="$1" what="$2"
  shift 2
  local deadline=$((SECONDS + limit))
  until "$@" > /dev/null 2>&1; do
    ((SECONDS < deadline)) || fail "timed out after $limit s waiting for $what"
    sleep 0.5
  done
}

alive() { [[ -n "$1" ]] && kill -0 "$1" 2> /dev/null; }

# stop_daemon NAME PID: SIGTERM, wait up to 15 s, then SIGKILL. Returns 1 if it had to be killed.
stop_daemon() {
  local name="$1" pid="$2" i
  alive "$pid" || return 0
  kill -TERM "$pid" 2> /dev/null || true
  for ((i = 0; i < 30; i++)); do
    alive "$pid" || {
      wait "$pid" 2> /dev/null || true
      return 0
    }
    sleep 0.5
  done
  echo "test-slurm: $name (pid $pid) did not stop on SIGTERM within 15 s; SIGKILL" >&2
  kill -KILL "$pid" 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
  return 1
}

# new_stepds: the slurmstepd processes that were not running before this script started slurmctld.
new_stepds() {
  local pid
  for pid in $(pgrep -x slurmstepd 2> /dev/null); do
    grep -qx "$pid" <<< "$stepd_before" || echo "$pid"
  done
}

cleanup() {
  local rc=$? cleanup_failed=0 pid
  set +e
  trap - ERR
  if ((${#job_ids[@]} > 0)) && alive "$slurmctld_pid"; then
    scancel "${job_ids[@]}" > /dev/null 2>&1
    for ((i = 0; i < 30; i++)); do
      [[ -z "$(squeue -h -j "$(
        IFS=,
        echo "${job_ids[*]}"
      )" 2> /dev/null)" ]] && break
      sleep 0.5
    done
  fi
  # A finished job's slurmstepd reports to slurmctld and exits on its own, which can take a few
  # seconds after squeue shows the job done: give the steps this run started up to 20 s.
  for ((i = 0; i < 40; i++)); do
    [[ -z "$(new_stepds)" ]] && break
    sleep 0.5
  done
  stop_daemon slurmd "$slurmd_pid" || cleanup_failed=1
  stop_daemon slurmctld "$slurmctld_pid" || cleanup_failed=1
  stop_daemon munged "$munged_pid" || cleanup_failed=1
  # A job step whose slurmd went away: stop the slurmstepd processes this run started (by pid).
  for pid in $(new_stepds); do
    echo "test-slurm: stopping leftover slurmstepd (pid $pid)" >&2
    kill -KILL "$pid" 2> /dev/null
    cleanup_failed=1
  done
  if [[ -n "$tmp" && -d "$tmp" ]]; then
    if ((rc != 0)); then
      for d in munged slurmctld slurmd; do
        f="$tmp/log/$d.log"
        [[ -s "$f" ]] || f="$tmp/log/$d.stderr" # it died before opening its log
        [[ -s "$f" ]] || continue
        echo "---- last lines of the $d log" >&2
        tail -n 12 "$f" >&2
      done
    fi
    if ((keep)); then
      echo "test-slurm: kept $tmp" >&2
    else
      rm -rf "$tmp"
    fi
  fi
  if ((rc == 0 && cleanup_failed)); then
    echo "test-slurm: FAIL in stage 'cleanup': a daemon or job step had to be killed" >&2
    rc=19
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'echo "test-slurm: interrupted in stage $stage" >&2; exit 130' INT
trap 'echo "test-slurm: terminated in stage $stage" >&2; exit 143' TERM

# ---------------------------------------------------------------------------------------------
enter install 10
need=(munged munge unmunge slurmctld slurmd sbatch squeue scontrol scancel sinfo)
missing=0
for c in "${need[@]}"; do
  command -v "$c" > /dev/null 2>&1 || missing=1
done
if ((missing)); then
  ((EUID == 0)) || fail "slurm-wlm/munge are not installed and installing them needs root"
  for p in slurm-wlm munge; do
    candidate="$(apt-cache policy "$p" 2> /dev/null | awk '/Candidate:/ {print $2}')"
    if [[ -z "$candidate" || "$candidate" == "(none)" ]]; then
      log "no candidate for $p: apt-get update"
      apt-get update -qq || fail "apt-get update failed"
      break
    fi
  done
  log "installing slurm-wlm munge (apt-get, non-interactive)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge \
    > /dev/null || fail "apt-get install slurm-wlm munge failed"
  for c in "${need[@]}"; do
    command -v "$c" > /dev/null 2>&1 || fail "'$c' is still missing after installing slurm-wlm and munge"
  done
fi
log "$(slurmctld -V), $(munged --version 2>&1 | head -n 1)"

# ---------------------------------------------------------------------------------------------
enter "hauv binary" 11
tmp="$(mktemp -d "${TMPDIR:-/tmp}/hauv-slurm-test.XXXXXX")"
chmod 755 "$tmp" # munged requires the socket's directories to be searchable by everyone
mkdir -p "$tmp/log" "$tmp/bin" "$tmp/out"
if [[ "$mode" == smoke ]]; then
  # The stand-in for `hauv`: records the arguments of `campaign ...` and `campaign merge ...`.
  hauv="$tmp/bin/hauv"
  cat > "$hauv" << 'STANDIN'
#!/usr/bin/env bash
set -euo pipefail
[[ "${1:-}" == campaign ]] || { echo "stand-in hauv: expected 'campaign', got '$*'" >&2; exit 64; }
shift
if [[ "${1:-}" == merge ]]; then
  shift
  dirs=() out=""
  while (($#)); do
    case "$1" in
      --out) out="$2"; shift 2 ;;
      *) dirs+=("$1"); shift ;;
    esac
  done
  [[ -n "$out" ]] || { echo "stand-in hauv: merge without --out" >&2; exit 64; }
  mkdir -p "$out"
  for d in "${dirs[@]}"; do cat "$d/shard.txt"; done > "$out/merged.txt"
  exit 0
fi
campaign="$1" shard="" threads="" out="" resume=no report=yes
shift
while (($#)); do
  case "$1" in
    --shard) shard="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --resume) resume=yes; shift ;;
    --no-report) report=no; shift ;;
    *) echo "stand-in hauv: unexpected argument '$1'" >&2; exit 64 ;;
  esac
done
mkdir -p "$out"
echo "campaign=$campaign shard=$shard threads=$threads out=$out resume=$resume report=$report" > "$out/shard.txt"
if [[ -n "${TEST_SLURM_SMOKE_FAIL_SHARD:-}" && "${shard%/*}" == "$TEST_SLURM_SMOKE_FAIL_SHARD" ]]; then
  echo "stand-in hauv: failing shard $shard on purpose (TEST_SLURM_SMOKE_FAIL_SHARD)" >&2
  exit 1
fi
STANDIN
  chmod 755 "$hauv"
  campaign="$tmp/smoke-campaign.toml"
  echo "# stand-in campaign file of test-slurm.sh --smoke" > "$campaign"
else
  campaign="$repo/scripts/slurm/test-campaign.toml"
  [[ -f "$campaign" ]] || fail "$campaign is missing"
  if [[ -n "${HAUV:-}" ]]; then
    hauv="$HAUV"
  elif command -v cargo > /dev/null 2>&1; then
    # cargo's target directory (CARGO_TARGET_DIR and .cargo/config included), and a build that
    # is a no-op when the binary is up to date, so that an edited source is never tested stale
    target_dir="$(cd "$repo" && cargo metadata --format-version 1 --no-deps |
      python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')" ||
      fail "cargo metadata failed in $repo"
    hauv="$target_dir/release/hauv"
    log "cargo build --release (-> $hauv)"
    (cd "$repo" && cargo build --release --quiet --bin hauv) || fail "cargo build --release failed"
  else
    hauv="$repo/target/release/hauv"
    log "no cargo on PATH: using $hauv as it is"
  fi
  [[ -x "$hauv" ]] || fail "the hauv binary '$hauv' is not executable"
  # (an older hauv reads `campaign` as a scenario name and prints its own help: look for --shard)
  help="$("$hauv" campaign --help 2> /dev/null || true)" # (not piped into grep -q: SIGPIPE)
  grep -q -- '--shard' <<< "$help" ||
    fail "'$hauv campaign --help' failed: this hauv has no campaign command (run with --smoke to test the Slurm scripts alone)"
fi

# ---------------------------------------------------------------------------------------------
enter munged 12
mkdir -m 700 "$tmp/munge-key"
mkdir -m 755 "$tmp/munge"
# A fresh 1024-bit key for this run only (munged refuses keys readable by others).
(umask 077 && head -c 128 /dev/urandom > "$tmp/munge-key/munge.key")
chmod 400 "$tmp/munge-key/munge.key"
sock="$tmp/munge/munge.socket"
munged --foreground --key-file="$tmp/munge-key/munge.key" --socket="$sock" \
  --pid-file="$tmp/munge/munged.pid" --seed-file="$tmp/munge/munged.seed" \
  --log-file="$tmp/log/munged.log" > "$tmp/log/munged.log" 2>&1 &
munged_pid=$!
munge_roundtrip() { munge -S "$sock" -n | unmunge -S "$sock"; }
wait_until 15 "munged to answer on $sock" munge_roundtrip
alive "$munged_pid" || fail "munged exited"

# ---------------------------------------------------------------------------------------------
enter slurmctld 13
# Two free TCP ports on the loopback (bound, then released for the daemons).
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])
') || fail "could not find two free ports"
cpus="$(nproc)"
mkdir -p "$tmp/state" "$tmp/spool"
: > "$tmp/plugstack.conf"
conf="$tmp/slurm.conf"
cat > "$conf" << CONF
# Generated by scripts/test-slurm.sh: one node on the loopback, no systemd, no cgroups.
ClusterName=hauvtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$tmp/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$tmp/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
SwitchType=switch/none
MailProg=/bin/true
ReturnToService=2
SlurmdParameters=config_overrides
MinJobAge=600
KillWait=5
InactiveLimit=0
Waittime=0
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$conf"
stepd_before="$(pgrep -x slurmstepd 2> /dev/null || true)"
slurmctld -D -f "$conf" > "$tmp/log/slurmctld.stderr" 2>&1 &
slurmctld_pid=$!
ctld_up() { alive "$slurmctld_pid" && scontrol ping | grep -q 'is UP'; }
wait_until 30 "slurmctld to answer scontrol ping (port $ctld_port)" ctld_up

# ---------------------------------------------------------------------------------------------
enter "slurmd/node" 14
slurmd -D -N localhost -f "$conf" > "$tmp/log/slurmd.stderr" 2>&1 &
slurmd_pid=$!
node_idle() { alive "$slurmd_pid" && [[ "$(sinfo -h -N -n localhost -o %T)" == idle ]]; }
wait_until 60 "node localhost to be idle (slurmd port $slurmd_port)" node_idle
log "node localhost idle: $(scontrol show node localhost | grep -o 'CPUTot=[0-9]*')"
if command -v ss > /dev/null 2>&1; then
  wide="$(ss -Hltn "( sport = :$ctld_port or sport = :$slurmd_port )" | awk '{print $4}' | grep -v '^127\.' || true)"
  [[ -z "$wide" ]] || fail "a daemon listens beyond the loopback: $wide"
  log "listening: $(ss -Hltn "( sport = :$ctld_port or sport = :$slurmd_port )" | awk '{print $4}' | tr '\n' ' ')"
fi

# ---------------------------------------------------------------------------------------------
enter submit 15
out="$tmp/out"
ids="$(HAUV="$hauv" "$repo/scripts/slurm/submit.sh" "$campaign" "$out" "$shards" \
  --cpus-per-task=1 --time=00:10:00)" || fail "scripts/slurm/submit.sh failed"
array_id="$(sed -n 's/^ARRAY_JOB_ID=//p' <<< "$ids")"
merge_id="$(sed -n 's/^MERGE_JOB_ID=//p' <<< "$ids")"
[[ "$array_id" =~ ^[0-9]+$ && "$merge_id" =~ ^[0-9]+$ ]] || fail "submit.sh printed '$ids'"
job_ids=("$array_id" "$merge_id")
log "array job $array_id ($shards tasks), merge job $merge_id (afterok:$array_id)"
dep="$(scontrol show job "$merge_id" | grep -o 'Dependency=[^ ]*')"
[[ "$dep" == "Dependency=afterok:${array_id}_*"* || "$dep" == "Dependency=afterok:$array_id"* ]] ||
  fail "the merge job's dependency is '$dep', not afterok:$array_id"

# ---------------------------------------------------------------------------------------------
enter jobs 16
show_job_logs() {
  local f
  for f in "$out"/logs/*; do
    [[ -s "$f" ]] || continue
    echo "---- job log $(basename "$f")" >&2
    tail -n 20 "$f" >&2
  done
}
deadline=$((SECONDS + job_timeout))
while :; do
  queue="$(squeue -h -j "$array_id,$merge_id" -o '%i %T %r')" || fail "squeue failed"
  [[ -n "$queue" ]] || break
  if grep -q DependencyNeverSatisfied <<< "$queue"; then
    show_job_logs
    fail "the merge job will never run (an array task failed; its log above): $(tr '\n' ';' <<< "$queue")"
  fi
  ((SECONDS < deadline)) || fail "timed out after $job_timeout s; still queued: $(tr '\n' ';' <<< "$queue")"
  sleep 1
done
# Every job is COMPLETED with exit code 0:0 (the controller keeps finished jobs MinJobAge = 600 s).
states="$(scontrol -o show job "$array_id"; scontrol -o show job "$merge_id")"
n_done="$(grep -c 'JobState=COMPLETED .*ExitCode=0:0' <<< "$states" || true)"
if ((n_done != shards + 1)); then
  show_job_logs
  fail "$n_done of $((shards + 1)) jobs COMPLETED with exit code 0: $(grep -o 'JobId=[0-9]* \|ArrayTaskId=[0-9]*\|JobState=[A-Z_]*\|ExitCode=[0-9:]*' <<< "$states" | tr '\n' ' ')"
fi
# The merge started no earlier than the last array task ended (afterok).
last_end="$(grep "ArrayJobId=$array_id " <<< "$states" | grep -o 'EndTime=[^ ]*' | cut -d= -f2 | sort | tail -n 1)"
merge_start="$(grep "JobId=$merge_id " <<< "$states" | grep -o 'StartTime=[^ ]*' | cut -d= -f2)"
[[ -n "$last_end" && -n "$merge_start" && ! "$merge_start" < "$last_end" ]] ||
  fail "the merge started at '$merge_start', before the last array task ended at '$last_end'"
grep -q "JobId=$merge_id .*JobState=COMPLETED" "$tmp/jobcomp.txt" ||
  fail "the merge job is not COMPLETED in the job completion log"
log "all $((shards + 1)) jobs COMPLETED, exit 0; merge started $merge_start, last task ended $last_end"

# ---------------------------------------------------------------------------------------------
if [[ "$mode" == smoke ]]; then
  enter comparison 18
  expected="$tmp/expected.txt"
  for ((k = 0; k < shards; k++)); do
    echo "campaign=$campaign shard=$k/$shards threads=1 out=$out/shard-$k resume=no report=no"
  done > "$expected"
  [[ -f "$out/merged/merged.txt" ]] || fail "$out/merged/merged.txt is missing"
  diff -u "$expected" "$out/merged/merged.txt" >&2 ||
    fail "the tasks' arguments or the merge order differ from the expected ones (diff above)"
  log "PASS (--smoke): $shards array tasks ran shard K/$shards with 1 thread into shard-K, the merge saw all in order"
else
  enter "single-process reference run" 17
  "$hauv" campaign "$campaign" --out "$tmp/single" --threads 2 > "$tmp/log/single.log" 2>&1 ||
    fail "$hauv campaign $campaign --out ... --threads 2 failed: $(tail -n 5 "$tmp/log/single.log")"

  enter comparison 18
  python3 "$repo/scripts/slurm/compare-campaign.py" "$tmp/single" "$out/merged" ||
    fail "the merged Slurm result differs from the single-process run (above)"
  log "PASS: $shards shards through Slurm, merged = the single-process run"
fi
