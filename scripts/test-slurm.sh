#!/usr/bin/env bash
# End-to-end test of the sharded sweep scripts on this machine (Debian 12, as root):
#   1. scripts/sweep-slurm.sbatch on a one-node Slurm cluster started here: a job array of 3
#      shards of tests/data/sweep/grid-20x20.json, then the merge job (--dependency=afterok);
#   2. scripts/sweep-parallel.sh with 3 shards through GNU parallel's local login (-S :);
# each merged output is compared (cmp) with a single-process `massx sweep` of the same grid.
#
# It installs slurm-wlm, munge and parallel if missing, makes a munge key if there is none,
# starts munged (unless one already answers), and starts slurmctld and slurmd from a slurm.conf
# in a temporary folder. Every daemon it started is stopped on exit, by its PID, and the
# temporary folder is removed. Prints "N passed, N failed"; exits 0 only if both pass.
#
# MASSX overrides the binary (default build/release/bin/massx, built here if missing).
# TEST_SLURM_KEEP=1 keeps the temporary folder (slurm.conf, logs, outputs) for a look.
#
# slurm.conf uses SlurmUser=root: the daemons, the state and spool folders, the logs and the
# test's files all live in one root-owned temporary folder (mode 0700), which the slurm user
# could not enter; running slurmctld as root avoids a chown/chmod of all of it and is what
# Slurm does by default when SlurmUser is not set.
set -uo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root" || exit 1
start_time=$SECONDS
log() { printf '[test-slurm %3ds] %s\n' $((SECONDS - start_time)) "$*"; }
die() { log "FATAL: $*"; exit 1; }

[[ $(id -u) -eq 0 ]] || die "run as root (it installs packages and starts munged, slurmctld, slurmd)"

# ---- packages ----------------------------------------------------------------------------------
need_install=0
for c in slurmctld slurmd sbatch squeue sinfo scontrol munged munge unmunge parallel; do
    command -v "$c" >/dev/null 2>&1 || need_install=1
done
if ((need_install)); then
    log "installing slurm-wlm munge parallel"
    export DEBIAN_FRONTEND=noninteractive
    pkgs=(slurm-wlm munge parallel)
    if ! apt-get install -y -q --no-install-recommends "${pkgs[@]}" </dev/null >/tmp/test-slurm-apt.log 2>&1; then
        log "apt-get install failed without an update; running apt-get update"
        apt-get update -q </dev/null >>/tmp/test-slurm-apt.log 2>&1 || { tail -20 /tmp/test-slurm-apt.log; die "apt-get update failed"; }
        apt-get install -y -q --no-install-recommends "${pkgs[@]}" </dev/null >>/tmp/test-slurm-apt.log 2>&1 \
            || { tail -20 /tmp/test-slurm-apt.log; die "apt-get install ${pkgs[*]} failed"; }
    fi
    rm -f /tmp/test-slurm-apt.log
fi

# ---- massx -------------------------------------------------------------------------------------
if [[ -n ${MASSX:-} ]]; then
    massx=$(realpath -e -- "$MASSX" 2>/dev/null) || die "MASSX='$MASSX' not found"
    [[ -x $massx ]] || die "MASSX='$MASSX' is not an executable"
else
    massx=$root/build/release/bin/massx
    if [[ ! -x $massx ]]; then
        log "building massx (release preset)"
        # A build from scratch takes about 90 s on 2 cores: build first to stay in 90 s.
        if ! { cmake --preset release && cmake --build --preset release -j2 --target massx; } >/tmp/test-slurm-build.log 2>&1; then
            tail -n 30 /tmp/test-slurm-build.log
            die "could not build $massx (scripts/setup.sh installs the build dependencies)"
        fi
        rm -f /tmp/test-slurm-build.log
    fi
fi
grid=$root/tests/data/sweep/grid-20x20.json
shards=3

# ---- temp dir, cleanup -------------------------------------------------------------------------
tmp=$(mktemp -d /tmp/test-slurm.XXXXXX)
pids=()       # daemons started here, stopped in reverse order
names=()
jobids=()

stop_pid() {  # stop_pid PID NAME: TERM, wait up to 5 s, then KILL
    local pid=$1 name=$2 i
    kill -0 "$pid" 2>/dev/null || return 0
    kill -TERM "$pid" 2>/dev/null
    for ((i = 0; i < 50; i++)); do
        kill -0 "$pid" 2>/dev/null || break
        sleep 0.1
    done
    if kill -0 "$pid" 2>/dev/null; then
        log "$name ($pid) still running after 5 s: kill -9"
        kill -KILL "$pid" 2>/dev/null
    fi
    wait "$pid" 2>/dev/null || true
}

cleanup() {
    local rc=$? i
    trap - EXIT INT TERM
    if ((${#jobids[@]})) && [[ -n ${slurmctld_pid:-} ]] && kill -0 "$slurmctld_pid" 2>/dev/null; then
        timeout 5 scancel "${jobids[@]}" >/dev/null 2>&1 || true
    fi
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        stop_pid "${pids[i]}" "${names[i]}"
    done
    if [[ -n ${TEST_SLURM_KEEP:-} ]]; then
        log "kept the temporary folder $tmp (TEST_SLURM_KEEP is set)"
    else
        rm -rf -- "$tmp"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# Every run below uses one copy of the binary: a rebuild of the work tree during the test
# must not make the reference and the shards come from different binaries.
cp -- "$massx" "$tmp/massx" || die "cannot copy $massx"
massx=$tmp/massx
export MASSX=$massx

show_logs() {
    local f
    for f in "$tmp"/slurmctld.log "$tmp"/slurmd.log "$tmp"/slurmctld.stderr "$tmp"/slurmd.stderr "$tmp"/job-*.out; do
        [[ -s $f ]] || continue
        # A daemon's stderr repeats its log file; it matters when the log was never opened.
        [[ $f == *.stderr && -s ${f%.stderr}.log ]] && continue
        echo "---- tail of ${f#"$tmp"/} ----"
        tail -n 25 -- "$f"
    done
    if [[ -n ${munged_log:-} && -s $munged_log ]]; then
        echo "---- tail of $munged_log ----"
        tail -n 10 -- "$munged_log"
    fi
}

passed=0 failed=0
pass() { log "PASS: $*"; passed=$((passed + 1)); }
fail() { log "FAIL: $*"; failed=$((failed + 1)); }

# ---- the reference: one process ----------------------------------------------------------------
"$massx" sweep "$grid" --out "$tmp/single.jsonl" 2>"$tmp/single.stderr" \
    || { cat "$tmp/single.stderr"; die "single-process massx sweep failed"; }
log "single-process sweep: $(wc -l <"$tmp/single.jsonl") rows"

# ---- munge -------------------------------------------------------------------------------------
munge_ok() { timeout 5 munge -n 2>/dev/null | timeout 5 unmunge >/dev/null 2>&1; }

start_munge() {
    local key=/etc/munge/munge.key pidfile=/run/munge/munged.pid i
    munged_log=/var/log/munge/munged.log
    if [[ ! -s $key ]]; then
        log "creating the munge key $key"
        mkdir -p /etc/munge
        if command -v mungekey >/dev/null 2>&1; then
            mungekey --create --keyfile="$key" --force || return 1
        else
            dd if=/dev/urandom of="$key" bs=1 count=1024 status=none || return 1
        fi
    fi
    chown munge:munge "$key" && chmod 0400 "$key" || return 1
    if munge_ok; then
        log "munged is already running: using it"
        return 0
    fi
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    chmod 0755 /run/munge
    rm -f "$pidfile"
    # munged forks into the background and writes its PID to the pid file.
    runuser -u munge -- /usr/sbin/munged --pid-file="$pidfile" || return 1
    for ((i = 0; i < 50; i++)); do
        [[ -s $pidfile ]] && break
        sleep 0.1
    done
    [[ -s $pidfile ]] || { log "munged wrote no pid file"; return 1; }
    pids+=("$(cat "$pidfile")"); names+=(munged)
    for ((i = 0; i < 50; i++)); do
        munge_ok && { log "munged started (pid ${pids[-1]})"; return 0; }
        sleep 0.1
    done
    log "munged does not answer"
    return 1
}

# ---- slurm -------------------------------------------------------------------------------------
node=$(hostname -s)
write_slurm_conf() {
    local nodeline
    # The node as slurmd sees it (CPUs, sockets, cores, threads, RealMemory), without UpTime.
    nodeline=$(slurmd -C 2>/dev/null | grep '^NodeName=' | sed -e 's/ *UpTime=.*//' -e "s/^NodeName=[^ ]*/NodeName=$node/")
    [[ -n $nodeline ]] || nodeline="NodeName=$node CPUs=$(nproc)"
    mkdir -p "$tmp/state" "$tmp/spool"
    cat >"$tmp/slurm.conf" <<EOF
ClusterName=massxtest
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=bf_interval=1
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
MailProg=/bin/true
ReturnToService=2
SlurmdParameters=config_overrides
DependencyParameters=kill_invalid_depend
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=5
$nodeline NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
    export SLURM_CONF=$tmp/slurm.conf
}

start_slurm() {
    local i state
    write_slurm_conf
    # -D: stay in the foreground, so $! is the daemon's own PID; -i: ignore any saved state.
    slurmctld -D -i >"$tmp/slurmctld.stderr" 2>&1 &
    slurmctld_pid=$!
    pids+=("$slurmctld_pid"); names+=(slurmctld)
    slurmd -D -N "$node" >"$tmp/slurmd.stderr" 2>&1 &
    pids+=($!); names+=(slurmd)
    log "slurmctld (pid $slurmctld_pid) and slurmd (pid $!) started"
    for ((i = 0; i < 30; i++)); do
        kill -0 "$slurmctld_pid" 2>/dev/null || { log "slurmctld exited"; return 1; }
        kill -0 "${pids[-1]}" 2>/dev/null || { log "slurmd exited"; return 1; }
        state=$(timeout 5 sinfo -h -N -n "$node" -o '%t' 2>/dev/null | head -n 1)
        if [[ $state == idle ]]; then
            log "node $node is idle"
            return 0
        fi
        sleep 1
    done
    log "node $node not idle after 30 s (state '${state:-none}')"
    timeout 5 scontrol show node "$node" 2>&1 | sed 's/^/    /'
    return 1
}

wait_jobs() {  # wait_jobs SECONDS JOBID...: until squeue lists none of them
    local limit=$1 t0=$SECONDS left
    shift
    while ((SECONDS - t0 < limit)); do
        left=$(timeout 5 squeue -h -j "$(IFS=,; echo "$*")" \
            -t PENDING,RUNNING,SUSPENDED,COMPLETING,CONFIGURING -o '%i %T %r' 2>&1) || {
            # squeue fails for job ids it no longer knows of: all done then.
            [[ $left == *"Invalid job id"* ]] && return 0
            log "squeue: $left"; sleep 1; continue; }
        [[ -z $left ]] && return 0
        sleep 0.5
    done
    log "jobs still queued after $limit s:"
    printf '%s\n' "$left" | sed 's/^/    /'
    return 1
}

check_slurm() {
    start_munge || return 1
    start_slurm || return 1
    local out=$tmp/slurm.jsonl common array_id merge_id state
    common="ALL,GRID=$grid,SHARDS=$shards,OUT=$out,MASSX=$massx"
    array_id=$(timeout 10 sbatch --parsable --array=0-$((shards - 1)) --export="$common" \
        --chdir="$tmp" --output="$tmp/job-%A_%a.out" scripts/sweep-slurm.sbatch) \
        || { log "sbatch of the array failed"; return 1; }
    array_id=${array_id%%;*}
    jobids+=("$array_id")
    merge_id=$(timeout 10 sbatch --parsable --dependency=afterok:"$array_id" --export="$common,MERGE=1" \
        --chdir="$tmp" --output="$tmp/job-merge-%j.out" scripts/sweep-slurm.sbatch) \
        || { log "sbatch of the merge job failed"; return 1; }
    merge_id=${merge_id%%;*}
    jobids+=("$merge_id")
    log "submitted array job $array_id ($shards tasks) and merge job $merge_id"
    wait_jobs 40 "$array_id" "$merge_id" || return 1
    state=$(timeout 5 scontrol show job "$merge_id" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -n 1)
    log "array and merge jobs done; merge job: ${state:-state unknown}"
    [[ $state == JobState=COMPLETED ]] || { log "merge job did not complete"; return 1; }
    [[ -f $out ]] || { log "no merged output $out"; return 1; }
    ls "$out".shard-* >/dev/null 2>&1 && { log "shard files left after the merge"; return 1; }
    cmp -- "$tmp/single.jsonl" "$out" || return 1
}

check_parallel() {
    local out=$tmp/parallel.jsonl
    scripts/sweep-parallel.sh "$grid" "$shards" "$out" -S : >"$tmp/parallel.log" 2>&1 \
        || { cat "$tmp/parallel.log"; log "sweep-parallel.sh failed"; return 1; }
    ls "$out".shard-* >/dev/null 2>&1 && { log "shard files left after the merge"; return 1; }
    cmp -- "$tmp/single.jsonl" "$out" || return 1
}

if check_slurm; then
    pass "Slurm job array ($shards shards) + merge job == single-process sweep"
else
    fail "Slurm job array ($shards shards) + merge job == single-process sweep"
    show_logs
fi
if check_parallel; then
    pass "sweep-parallel.sh -S : ($shards shards) == single-process sweep"
else
    fail "sweep-parallel.sh -S : ($shards shards) == single-process sweep"
fi
log "done in $((SECONDS - start_time)) s"
echo "$passed passed, $failed failed"
((failed == 0 && passed == 2))
