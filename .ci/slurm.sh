#!/usr/bin/env bash
# A one-node Slurm cluster on this machine for the study's Slurm test (docs/study.md):
# installs Debian's slurm-wlm + munge where missing, creates a munge key, writes a
# slurm.conf (this host, its CPUs; no cgroups, no accounting) under a temporary folder,
# starts munged, slurmctld and slurmd, and waits until `sinfo` shows the node idle.
#
# Source it (`. .ci/slurm.sh`): it exports SLURM_CONF (the generated configuration) and
# ICEDEM_REQUIRE_SLURM=1, so that the Slurm test runs and fails rather than skips. Every
# wait has a timeout; on any failure it prints the daemons' logs and returns non-zero.
# Run as root (CI); the daemons are left running for the tests.

icedem_slurm_up() {
    # Already up (sourced twice): nothing to start.
    if [ -n "${SLURM_CONF:-}" ] && timeout 5 sinfo -h -o %T 2>/dev/null | grep -qx idle; then
        export ICEDEM_REQUIRE_SLURM=1
        echo "slurm.sh: Slurm already up (SLURM_CONF=$SLURM_CONF)"
        return 0
    fi
    local fail
    fail() { echo "slurm.sh: $*" >&2; for f in "$ICEDEM_SLURM_DIR"/*.log; do [ -f "$f" ] && { echo "--- $f" >&2; tail -n 30 "$f" >&2; }; done; return 1; }
    if ! command -v sbatch >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
        local SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
        $SUDO apt-get update -qq || true
        DEBIAN_FRONTEND=noninteractive timeout 900 $SUDO apt-get install -y -qq slurm-wlm munge \
            || { echo "slurm.sh: apt-get install slurm-wlm munge failed" >&2; return 1; }
    fi
    local host cpus
    host="$(hostname -s)"
    cpus="$(nproc)"
    ICEDEM_SLURM_DIR="${ICEDEM_SLURM_DIR:-$(mktemp -d /tmp/icedem-slurm.XXXXXX)}"
    mkdir -p "$ICEDEM_SLURM_DIR/state" "$ICEDEM_SLURM_DIR/spool"

    # munge: a key, its folders owned by the munge user, the daemon.
    if ! munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
        mkdir -p /etc/munge /run/munge /var/log/munge /var/lib/munge
        if [ ! -s /etc/munge/munge.key ]; then
            dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
        fi
        chmod 400 /etc/munge/munge.key
        if id munge >/dev/null 2>&1; then
            chown -R munge:munge /etc/munge /run/munge /var/log/munge /var/lib/munge
            chmod 700 /etc/munge; chmod 755 /run/munge
            timeout 20 runuser -u munge -- munged || fail "munged did not start" || return 1
        else
            timeout 20 munged --force || fail "munged did not start" || return 1
        fi
        local i
        for i in $(seq 1 20); do munge -n </dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.5; done
        munge -n </dev/null | unmunge >/dev/null 2>&1 || fail "munge does not answer" || return 1
    fi

    export SLURM_CONF="$ICEDEM_SLURM_DIR/slurm.conf"
    cat >"$SLURM_CONF" <<CONF
ClusterName=icedem-ci
SlurmctldHost=$host
AuthType=auth/munge
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$ICEDEM_SLURM_DIR/state
SlurmdSpoolDir=$ICEDEM_SLURM_DIR/spool
SlurmctldPidFile=$ICEDEM_SLURM_DIR/slurmctld.pid
SlurmdPidFile=$ICEDEM_SLURM_DIR/slurmd.pid
SlurmctldLogFile=$ICEDEM_SLURM_DIR/slurmctld.log
SlurmdLogFile=$ICEDEM_SLURM_DIR/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
SlurmdTimeout=30
InactiveLimit=0
KillWait=10
MinJobAge=300
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    timeout 30 slurmctld || fail "slurmctld did not start" || return 1
    timeout 30 slurmd || fail "slurmd did not start" || return 1
    local t
    for t in $(seq 1 60); do
        if timeout 5 sinfo -h -n "$host" -o %T 2>/dev/null | grep -qx idle; then break; fi
        # A node left down by an earlier cluster: bring it back.
        timeout 5 scontrol update nodename="$host" state=resume >/dev/null 2>&1 || true
        sleep 1
    done
    timeout 5 sinfo -h -n "$host" -o %T 2>/dev/null | grep -qx idle \
        || fail "the node $host is not idle after 60 s: $(timeout 5 sinfo -h -o '%T %E' 2>&1)" || return 1
    export ICEDEM_REQUIRE_SLURM=1
    echo "slurm.sh: one-node Slurm up ($host, $cpus CPUs, $(sinfo --version)); SLURM_CONF=$SLURM_CONF ICEDEM_REQUIRE_SLURM=1"
}

if [[ "${BASH_SOURCE[0]}" == "$0" ]]; then
    set -uo pipefail
    icedem_slurm_up || exit 1
    echo "export SLURM_CONF=$SLURM_CONF ICEDEM_REQUIRE_SLURM=1"
else
    icedem_slurm_up
fi
