#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine, and a smoke subset of the DAG run through it with the
# workflow's slurm profile (docs/cluster.md).  Needs root (apt-get, the daemons) and the executor plugin
# (`pip install -e ".[slurm]"`) in the Python environment whose `snakemake` is on PATH.
#
#   benchmarks/slurm_local.sh            everything: install if missing, start the daemons, run the smoke
#                                        targets through Slurm (slurm profile) and locally (--cores 1), the
#                                        Lift expert through the gpu profile, a longer run cancelled with
#                                        scancel mid-way (Snakemake resubmits it, it resumes from state.pkl)
#                                        and the same run uninterrupted, compare, stop (also on failure)
#   benchmarks/slurm_local.sh start      install if missing, write slurm.conf, start munged/slurmctld/slurmd
#   benchmarks/slurm_local.sh stop       stop the daemons this script started
#   benchmarks/slurm_local.sh smoke      the three runs and the comparison (benchmarks/slurm_local_check.py),
#                                        against daemons already started
#
# Environment: SLURM_LOCAL_DIR (config, state and daemon logs; default /tmp/steerbench-slurm),
# SLURM_LOCAL_WORK (the run folders slurm/, gpu/, local/; default a fresh folder under SLURM_LOCAL_DIR),
# SLURM_LOCAL_NICE (niceness of slurmd, so of every job, and of the local run; default 10).
# Exit status 3: the cluster could not be set up here (no root, no apt, a daemon did not start) -- the
# pytest wrapper (tests/test_slurm.py) skips on it; any other non-zero status is a real failure.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DIR="${SLURM_LOCAL_DIR:-/tmp/steerbench-slurm}"
NICE="${SLURM_LOCAL_NICE:-10}"
export SLURM_CONF="$DIR/slurm.conf"
ETC_CONF=/etc/slurm/slurm.conf
NODE="$(hostname -s)"
SCALE=smoke
TARGETS=(
    "results/$SCALE/demos/lift.hdf5"
    "results/$SCALE/experts/lift/selected.json"
    "results/$SCALE/runs/lift/steer/stagnation/seed0/metrics.csv"
)
# Lift only, so fit_humans waits for one task's panel, not three: 6 jobs.
CONFIG=(scale="$SCALE" "tasks=[lift]")
# The run cancelled mid-way: the smoke run made long enough (3000 env steps, a checkpoint after each
# evaluation, every 500) that scancel catches it between its first checkpoint and its end.
CANCEL_RUN="results/$SCALE/runs/lift/steer/stagnation/seed0"
CANCEL_STEPS=3000
CANCEL_EVAL_EVERY=500

log() { printf '[slurm_local %(%H:%M:%S)T] %s\n' -1 "$*" >&2; }
cannot() { log "cannot set up Slurm here: $*"; exit 3; }

install_packages() {
    local missing=()
    command -v slurmctld >/dev/null || missing+=(slurmctld)
    command -v slurmd >/dev/null || missing+=(slurmd)
    command -v sbatch >/dev/null || missing+=(slurm-client)
    command -v munged >/dev/null || missing+=(munge)
    [ ${#missing[@]} -eq 0 ] && return 0
    [ "$(id -u)" -eq 0 ] || cannot "missing ${missing[*]} and not root"
    command -v apt-get >/dev/null || cannot "missing ${missing[*]} and no apt-get"
    log "installing slurm-wlm munge (missing: ${missing[*]})"
    { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge; } \
        >"$DIR/apt.log" 2>&1 || cannot "apt-get install failed (see $DIR/apt.log)"
}

write_conf() {
    local mem_kb real_mb topology
    mem_kb=$(awk '/^MemTotal:/ {print $2}' /proc/meminfo)
    real_mb=$((mem_kb / 1024 * 85 / 100))   # a margin below the machine's, so slurmd never finds less
    # CPUs, sockets, cores and threads as slurmd sees them (else it reports "reconfigured" boundaries).
    topology=$(slurmd -C 2>/dev/null | head -1 | tr ' ' '\n' | grep -E '^(CPUs|Boards|SocketsPerBoard|CoresPerSocket|ThreadsPerCore)=' | tr '\n' ' ')
    [ -n "$topology" ] || topology="CPUs=$(nproc)"
    rm -rf "$DIR/state" "$DIR/spool" "$DIR/log"   # a fresh cluster each start: job ids from 1, empty logs
    mkdir -p "$DIR/state" "$DIR/spool" "$DIR/log"
    cat >"$SLURM_CONF" <<EOF
# Written by benchmarks/slurm_local.sh: one node, this machine, no accounting database.
ClusterName=steerbench
SlurmctldHost=$NODE(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
SwitchType=switch/none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
PropagatePrioProcess=0
ReturnToService=2
# No slurmdbd: sacct has nothing to ask, so the plugin polls squeue, which needs finished jobs kept for
# at least 3x its first status interval (profile slurm-test) -- 10 minutes here.
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MinJobAge=600
# One line per finished job (id, name, state, node, start, end): the record that the jobs ran here.
JobCompType=jobcomp/filetxt
JobCompLoc=$DIR/log/jobcomp.txt
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
SlurmctldTimeout=60
SlurmdTimeout=60
InactiveLimit=0
KillWait=30
# One pretend GPU (a count, no device file): enough for the gpu profile's --gres=gpu:1 to be scheduled;
# the job sees no CUDA device, so JAX runs on the CPU.
GresTypes=gpu
NodeName=$NODE NodeAddr=127.0.0.1 ${topology}RealMemory=$real_mb Gres=gpu:1 State=UNKNOWN
PartitionName=local Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
    echo "NodeName=$NODE Name=gpu File=/dev/null" >"$DIR/gres.conf"
    log "wrote $SLURM_CONF (node $NODE: ${topology}RealMemory=$real_mb)"
    # The jobstep plugin drops every SLURM_* variable (SLURM_CONF too) before its srun inside the job,
    # so srun reads the default path: link it to this file, unless another cluster's config is there.
    if [ -e "$ETC_CONF" ] || [ -L "$ETC_CONF" ]; then
        [ "$(readlink "$ETC_CONF" 2>/dev/null)" = "$SLURM_CONF" ] \
            || cannot "$ETC_CONF exists and is not this script's link (another cluster's config?)"
    else
        mkdir -p "$(dirname "$ETC_CONF")"
        ln -s "$SLURM_CONF" "$ETC_CONF"
        echo link >>"$DIR/started"
    fi
}

started() { [ -f "$DIR/started" ] && grep -qx "$1" "$DIR/started"; }

# The exit traps stop only a cluster that this invocation started: a start refused because another run's
# cluster is up (same SLURM_LOCAL_DIR) must leave that one alone.
OWN=0
stop_own() { [ "$OWN" = 1 ] && stop; return 0; }

start_munge() {
    if munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
        log "munged already running"
        return 0
    fi
    [ -f /etc/munge/munge.key ] || { [ -x /usr/sbin/mungekey ] && mungekey --create >/dev/null 2>&1; } \
        || cannot "no /etc/munge/munge.key"
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge /etc/munge/munge.key 2>/dev/null || true
    chmod 0755 /run/munge
    runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid >"$DIR/log/munged.out" 2>&1 \
        || cannot "munged did not start ($(cat "$DIR/log/munged.out"))"
    echo munged >>"$DIR/started"
    for _ in $(seq 20); do
        munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1 && return 0
        sleep 0.5
    done
    cannot "munged does not answer"
}

start() {
    mkdir -p "$DIR"
    install_packages
    [ "$(id -u)" -eq 0 ] || cannot "the daemons need root"
    if [ -f "$DIR/slurmctld.pid" ] && kill -0 "$(cat "$DIR/slurmctld.pid")" 2>/dev/null; then
        cannot "a slurmctld from $DIR is already running (benchmarks/slurm_local.sh stop)"
    fi
    local other
    other=$({ pgrep -x slurmctld; pgrep -x slurmd; } | tr '\n' ' ' || true)   # another cluster's hold the ports
    [ -z "$other" ] || cannot "Slurm daemons are already running here (pids $other), not this script's"
    : >"$DIR/started"
    OWN=1   # from here on this invocation's cluster: its exit trap may stop it
    write_conf
    start_munge
    slurmctld -f "$SLURM_CONF" || cannot "slurmctld did not start (see $DIR/log/slurmctld.log)"
    echo slurmctld >>"$DIR/started"
    # Every job is slurmd's child: niced here, so the jobs are too (PropagatePrioProcess=0).
    nice -n "$NICE" slurmd -f "$SLURM_CONF" || cannot "slurmd did not start (see $DIR/log/slurmd.log)"
    echo slurmd >>"$DIR/started"
    local state=""
    for _ in $(seq 60); do
        state=$(sinfo -h -N -n "$NODE" -o %t 2>/dev/null || true)
        [ "$state" = idle ] && break
        sleep 1
    done
    [ "$state" = idle ] || cannot "node $NODE is '${state:-not answering}', not idle, after 60 s (see $DIR/log)"
    log "cluster up: $(sinfo -h -o '%P %a %D %t %c CPUs %m MB' | head -1)"
}

stop_pidfile() {
    local name=$1 pidfile=$2 pid
    started "$name" || return 0
    [ -f "$pidfile" ] || return 0
    pid=$(cat "$pidfile")
    if kill -0 "$pid" 2>/dev/null; then
        kill "$pid" 2>/dev/null || true
        for _ in $(seq 20); do kill -0 "$pid" 2>/dev/null || break; sleep 0.5; done
        if kill -0 "$pid" 2>/dev/null; then kill -9 "$pid" 2>/dev/null || true; fi
    fi
    log "stopped $name ($pid)"
}

stop() {
    [ -f "$DIR/started" ] || return 0
    stop_pidfile slurmd "$DIR/slurmd.pid"
    stop_pidfile slurmctld "$DIR/slurmctld.pid"
    stop_pidfile munged /run/munge/munged.pid
    if started link && [ "$(readlink "$ETC_CONF" 2>/dev/null)" = "$SLURM_CONF" ]; then
        rm -f "$ETC_CONF"
        log "removed the link $ETC_CONF"
    fi
    rm -f "$DIR/started"
}

copy_workflow() {   # as tests/test_workflow.py's workdir fixture: results never land in the checkout
    mkdir -p "$1"
    cp "$ROOT/Snakefile" "$ROOT/config.yaml" "$1/"
    cp -r "$ROOT/workflow" "$ROOT/experts" "$ROOT/shipped" "$1/"
}

elapsed_since() { python3 -c "import sys, time; print(f'{time.time() - float(sys.argv[1]):.0f}')" "$1"; }

run_slurm() {   # NAME PROFILE TARGET...: one Slurm run in $work/NAME, its wall time in $work/NAME.seconds
    local name=$1 profile=$2 t0
    shift 2
    log "$name: snakemake --profile workflow/profiles/$profile --profile workflow/profiles/slurm-test -- $*"
    t0=$(date +%s.%N)
    (cd "$work/$name" && snakemake --profile "workflow/profiles/$profile" --profile workflow/profiles/slurm-test \
        --config "${CONFIG[@]}" -- "$@") >"$work/$name.log" 2>&1 \
        || { tail -40 "$work/$name.log" >&2; log "the $name run failed (log: $work/$name.log)"; exit 1; }
    elapsed_since "$t0" >"$work/$name.seconds"
    log "$name run: $(cat "$work/$name.seconds") s"
}

run_local() {   # NAME SNAKEMAKE_ARGS...: one local run (--cores 1, niced) in $work/NAME, its wall time in NAME.seconds
    local name=$1 t0
    shift
    log "$name: nice -n $NICE snakemake --cores 1 $*"
    t0=$(date +%s.%N)
    (cd "$work/$name" && nice -n "$NICE" snakemake --cores 1 "$@") >"$work/$name.log" 2>&1 \
        || { tail -40 "$work/$name.log" >&2; log "the $name run failed (log: $work/$name.log)"; exit 1; }
    elapsed_since "$t0" >"$work/$name.seconds"
    log "$name run: $(cat "$work/$name.seconds") s"
}

smoke() {
    command -v snakemake >/dev/null || { log "no snakemake on PATH"; exit 1; }
    python3 -c "import snakemake_executor_plugin_slurm" 2>/dev/null \
        || { log "the executor plugin is missing: pip install -e \".[slurm]\""; exit 1; }
    sinfo -h >/dev/null 2>&1 || { log "no Slurm answers at $SLURM_CONF (benchmarks/slurm_local.sh start)"; exit 1; }
    work="${SLURM_LOCAL_WORK:-$(mktemp -d "$DIR/work.XXXX")}"
    local name
    for name in slurm gpu local; do copy_workflow "$work/$name"; done
    log "work folders: $work/{slurm,gpu,local}"
    export MUJOCO_GL="${MUJOCO_GL:-disable}"

    # The slurm profile (CPUs) on the smoke targets; the gpu profile on the expert alone (demos, expert),
    # so that its --gres=gpu:1 meets Slurm too (the node's pretend GPU).
    run_slurm slurm slurm "${TARGETS[@]}"
    run_slurm gpu gpu "results/$SCALE/experts/lift/selected.json"
    squeue --states=all -h -o '%i|%b' >"$work/squeue.txt"   # GRES per job (finished ones kept MinJobAge)

    run_local local --config "${CONFIG[@]}" -- "${TARGETS[@]}"

    cancel_and_resume

    python3 "$ROOT/benchmarks/slurm_local_check.py" "$work" "$DIR/log/jobcomp.txt" "$SCALE"
}

# A run cancelled with scancel (as a preemption or a timeout would end it) must be resubmitted by Snakemake
# (the profile's retries) and resume from its last checkpoint to the numbers of an uninterrupted run.
# cancel/ and cancel-local/ start as copies of slurm/ and local/ (their demos, expert and fitted humans,
# with Snakemake's records), without the run, which both make again at CANCEL_STEPS.
cancel_and_resume() {
    local pid jobid t0
    printf 'scales:\n  %s:\n    runs:\n      total_steps: {lift: %s}\n      eval_every: %s\n' \
        "$SCALE" "$CANCEL_STEPS" "$CANCEL_EVAL_EVERY" >"$work/cancel.yaml"
    cp -a "$work/slurm" "$work/cancel"
    cp -a "$work/local" "$work/cancel-local"
    rm -rf "$work/cancel/$CANCEL_RUN" "$work/cancel-local/$CANCEL_RUN" "$work/cancel/.snakemake/slurm_logs"

    log "cancel: snakemake --profile workflow/profiles/slurm --profile workflow/profiles/slurm-test" \
        "--configfile cancel.yaml -- $CANCEL_RUN/metrics.csv, scancel after its second checkpoint"
    t0=$(date +%s.%N)
    (cd "$work/cancel" && snakemake --profile workflow/profiles/slurm --profile workflow/profiles/slurm-test \
        --configfile "$work/cancel.yaml" --config "${CONFIG[@]}" -- "$CANCEL_RUN/metrics.csv") \
        >"$work/cancel.log" 2>&1 &
    pid=$!
    # The first state.pkl is the checkpoint after the evaluation at step 0; cancel after the next one (the
    # first episode boundary past step CANCEL_EVAL_EVERY), so that the resubmitted job has steps to skip.
    local state="$work/cancel/$CANCEL_RUN/state.pkl" marker="$work/cancel.first-checkpoint"
    for _ in $(seq 1800); do
        if [ -f "$state" ]; then
            [ -f "$marker" ] || touch "$marker"
            [ "$state" -nt "$marker" ] && break
        fi
        kill -0 "$pid" 2>/dev/null || break
        sleep 0.5
    done
    if ! [ "$state" -nt "$marker" ]; then
        kill "$pid" 2>/dev/null || true
        tail -40 "$work/cancel.log" >&2
        log "the cancel run wrote no checkpoint past step 0 (log: $work/cancel.log)"
        exit 1
    fi
    jobid=$(grep -oE 'submitted with SLURM jobid [0-9]+' "$work/cancel.log" | tail -1 | awk '{print $NF}')
    [ -n "$jobid" ] || { kill "$pid" 2>/dev/null || true; log "no Slurm job id in $work/cancel.log"; exit 1; }
    scancel "$jobid"
    echo "$jobid" >"$work/cancel.cancelled"
    log "cancel: scancel $jobid after its checkpoint past step 0; Snakemake should resubmit it"
    wait "$pid" || { tail -40 "$work/cancel.log" >&2; log "the cancel run failed (log: $work/cancel.log)"; exit 1; }
    elapsed_since "$t0" >"$work/cancel.seconds"
    log "cancel run: $(cat "$work/cancel.seconds") s"

    run_local cancel-local --configfile "$work/cancel.yaml" --config "${CONFIG[@]}" -- "$CANCEL_RUN/metrics.csv"
}

case "${1:-all}" in
    start)
        trap 'status=$?; [ $status -eq 0 ] || stop_own; exit $status' EXIT   # a half-started cluster goes down
        start
        trap - EXIT
        ;;
    stop) stop ;;
    smoke) smoke ;;
    all)
        trap stop_own EXIT
        start
        smoke
        ;;
    *) echo "usage: $0 [all|start|stop|smoke]" >&2; exit 2 ;;
esac
