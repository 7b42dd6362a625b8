#!/usr/bin/env bash
# The cluster path for real: a single-node Slurm (slurmctld and slurmd on localhost, munge for
# authentication, everything configured, logged and kept in a temporary folder) renders the demo
# in 4 parts through scripts/slurm/submit.sh (a job array, then a merge job after it), and the
# merged EXR is compared with a local single-machine `relief render` of the same options, within
# the float-rounding bound of film/render_parts.h (relief_merge_check).
#
#   tests/slurm/slurm_test.sh BUILD_DIR        (BUILD_DIR holds relief and relief_merge_check)
#
# Installs nothing: scripts/install-deps.sh installs slurm-wlm and munge. Where those are not
# installed it prints why and exits 0. Runs as root (slurmd starts jobs as their user).
set -euo pipefail
cd "$(dirname "$0")/../.."
build="$(cd "${1:-build}" && pwd)"
relief="$build/relief" checker="$build/relief_merge_check"
[ -x "$relief" ] && [ -x "$checker" ] || { echo "slurm_test: $build lacks relief or relief_merge_check (build them first)" >&2; exit 1; }

missing=()
for c in munged mungekey slurmctld slurmd sbatch sinfo scontrol squeue; do command -v "$c" >/dev/null || missing+=("$c"); done
if [ ${#missing[@]} -gt 0 ]; then
  echo "slurm_test: skipped: ${missing[*]} not installed (packages slurm-wlm and munge; scripts/install-deps.sh installs them)"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "slurm_test: skipped: needs root (slurmd and SlurmUser=root in this single-node setup)"
  exit 0
fi

start=$SECONDS
tmp="$(mktemp -d /tmp/relief-slurm.XXXXXX)"
chmod 700 "$tmp"
mkdir -p "$tmp"/{munge,state,spool,log,work}
chmod 700 "$tmp/munge"
export SLURM_CONF="$tmp/slurm.conf"
ok=0
cleanup() {
  # Stop what this test started, by the pids it recorded.
  scontrol shutdown >/dev/null 2>&1 || true
  local pids=() f p
  for f in "$tmp/slurmd.pid" "$tmp/slurmctld.pid" "$tmp/munge/munged.pid"; do
    [ -f "$f" ] && pids+=("$(cat "$f")")
  done
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  # The daemons write their state as they stop: wait for them (5 s at most) before removing it.
  for _ in $(seq 1 50); do
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.1
  done
  if [ "$ok" != 1 ]; then
    for f in "$tmp"/log/*.log "$tmp"/work/*.parts.*/slurm-*.out; do
      [ -f "$f" ] && { echo "---- $f (last 40 lines)"; tail -n 40 "$f"; }
    done
  fi
  rm -rf "$tmp"
}
trap cleanup EXIT

# Two free TCP ports for slurmctld and slurmd.
used="$(ss -Htan 2>/dev/null | awk '{print $4}' | sed 's/.*://' || true)"
pick_port() {
  local p
  for p in $(shuf -i 20000-60000 -n 50); do
    grep -qx "$p" <<<"$used" || { used+=$'\n'"$p"; echo "$p"; return; }
  done
  echo "slurm_test: no free port" >&2; exit 1
}
ctld_port="$(pick_port)" slurmd_port="$(pick_port)"

mungekey --create --keyfile="$tmp/munge/munge.key"
munged --force --socket="$tmp/munge/munge.socket" --key-file="$tmp/munge/munge.key" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/munged.seed"

host="$(hostname -s)"
cat >"$SLURM_CONF" <<CONF
ClusterName=relieftest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups, no systemd: processes tracked by their parent pids, no task binding.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=relief Nodes=localhost Default=YES MaxTime=10 State=UP
CONF
slurmctld
slurmd -N localhost
for _ in $(seq 1 100); do
  sinfo -h -o %T 2>/dev/null | grep -qx idle && break
  sleep 0.2
done
sinfo -h -o %T | grep -qx idle || { echo "slurm_test: the node did not come up idle" >&2; exit 1; }
echo "slurm_test: single-node Slurm up in $(( SECONDS - start )) s ($(nproc) CPUs, ports $ctld_port/$slurmd_port)"

# The demo at a small size with the AOVs whose bound is stated (radiance, normal, depth).
args=(--width 64 --height 48 --max-depth 4 --aov normal,depth -q)
spp=12
cd "$tmp/work"
echo "slurm_test: submitting 4 parts of the demo at ${spp} spp, then the merge (job ids follow)"
timeout 60 bash "$OLDPWD/scripts/slurm/submit.sh" --parts 4 --spp "$spp" --relief "$relief" --wait \
  --sbatch --time=2 - merged.exr -- "${args[@]}"
ls "$tmp"/work/merged.exr.parts.*/part_{0,1,2,3}.exr >/dev/null
"$relief" render "${args[@]}" --spp "$spp" -o local.exr
"$checker" merged.exr local.exr

# A part that fails (a bad option, in every array task): the merge job is cancelled, not run on
# what is there, and submit.sh --wait says so with a non-zero status.
echo "slurm_test: submitting 2 failing parts (exit status expected non-zero)"
status=0
timeout 60 bash "$OLDPWD/scripts/slurm/submit.sh" --parts 2 --spp 2 --relief "$relief" --wait \
  --sbatch --time=2 - failed.exr -- --max-depth -1 -q || status=$?
[ "$status" -ne 0 ] && [ "$status" -ne 124 ] || { echo "slurm_test: failing parts gave status $status" >&2; exit 1; }
[ ! -e failed.exr ] || { echo "slurm_test: failed.exr was written from failed parts" >&2; exit 1; }
ok=1
echo "slurm_test: passed in $(( SECONDS - start )) s"
