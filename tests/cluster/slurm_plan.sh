# A plan run on Slurm: starts a one-node Slurm cluster on localhost inside one temp folder (munged
# with its own key and socket, slurmctld and slurmd from a generated slurm.conf on random ports),
# submits a plan of 4 row strips x 2 frame ranges as one job array (`sbatch --array=0-7`, each
# task running its line of jobs.txt), waits, merges, and compares the merged bake with a
# single-process bake of the same preset (the reference method: tiles exact by the tile contract). The daemons are stopped and their folder removed on
# every way out. Skipped (77) only where slurm-wlm or munge is missing or the daemons cannot start.
source "$(dirname "$0")/../cli/common.sh"
for p in munged slurmctld slurmd sbatch sinfo squeue; do
  command -v "$p" >/dev/null || skip "$p not found (Debian packages slurm-wlm and munge)"
done
[ "$(id -u)" = 0 ] || skip "slurmd runs jobs as other users only as root; run this test as root"
t=$(scratch slurm_plan)
# The socket path must stay short (sun_path is 108 bytes): the cluster lives in /tmp.
d=$(mktemp -d /tmp/daybake-slurm.XXXXXX)
stop() {
  local pids=()
  for f in "$d/run/slurmd.pid" "$d/run/slurmctld.pid" "$d/munge/munged.pid"; do
    [ -f "$f" ] && pids+=("$(cat "$f")")
  done
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for _ in $(seq 50); do
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.2
  done
  rm -rf "$d"
}
trap stop EXIT

host=$(hostname -s)
mkdir -p "$d"/{munge,state,spool,log,run}
chmod 700 "$d/munge"
dd if=/dev/urandom of="$d/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$d/munge/munge.key"
munged --key-file="$d/munge/munge.key" --socket="$d/munge/socket" --pid-file="$d/munge/munged.pid" \
  --log-file="$d/munge/munged.log" --seed-file="$d/munge/seed" -f || skip "munged does not start"
port=$((20000 + RANDOM % 20000))
cat > "$d/slurm.conf" <<CONF
ClusterName=daybaketest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$d/munge/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/run/slurmctld.pid
SlurmdPidFile=$d/run/slurmd.pid
SlurmctldLogFile=$d/log/slurmctld.log
SlurmdLogFile=$d/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$d/slurm.conf"
slurmctld -f "$d/slurm.conf" || skip "slurmctld does not start: $(tail -3 "$d/log/slurmctld.log" 2>/dev/null)"
slurmd -f "$d/slurm.conf" || skip "slurmd does not start: $(tail -3 "$d/log/slurmd.log" 2>/dev/null)"
up=0
for _ in $(seq 60); do
  if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then up=1; break; fi
  sleep 0.5
done
[ "$up" = 1 ] || skip "the one-node cluster did not come up: $(tail -5 "$d"/log/*.log 2>/dev/null)"

cd "$t"
common=(--set terrain.size=80 --set sun.step=150 --set light.method=reference --set output.texture_array=t.ktx2 --set output.sun_hours=sun.tif)
"$DAYBAKE_BIN" bake "${common[@]}" --out whole --quiet
"$DAYBAKE_BIN" plan "${common[@]}" --tiles 4 --ranges 2 --out bake >/dev/null 2>&1
jobs=$(grep -c ' bake ' bake/jobs.txt)
[ "$jobs" = 8 ] || fail "4 tiles x 2 ranges gave $jobs jobs"
# The batch script of the README's "Beyond one machine" section, with the plan's folder filled in.
cat > batch.sh <<BATCH
#!/bin/bash
#SBATCH --job-name=daybake
#SBATCH --array=0-$((jobs - 1))
#SBATCH --cpus-per-task=1
#SBATCH --output=$t/slurm-%A_%a.out
set -euo pipefail
line=\$(sed -n "\$((SLURM_ARRAY_TASK_ID + 1))p" "$t/bake/jobs.txt")
exec bash -c "\$line"
BATCH
timeout 240 sbatch --wait --quiet batch.sh || { cat "$t"/slurm-*.out >&2 || true; fail "the job array failed"; }
[ "$(ls slurm-*_*.out | wc -l)" = "$jobs" ] || fail "Slurm ran $(ls slurm-*_*.out | wc -l) array tasks, not $jobs"
[ "$(ls bake/parts/*/manifest_*.json | wc -l)" = "$jobs" ] || fail "not every task left its part"
"$DAYBAKE_BIN" merge bake --quiet
sums() { grep -o '"checksum": *"[0-9a-f]\{32\}"' "$1" | sed 's/.*"\([0-9a-f]*\)"$/\1/'; }
[ "$(sums whole/manifest.json)" = "$(sums bake/manifest.json)" ] || fail "the Slurm bake's checksums differ from one process's"
for f in t.ktx2 sun.tif preview.mp4; do cmp -s "whole/$f" "bake/$f" || fail "$f differs from the single-process bake"; done
"$DAYBAKE_BIN" verify bake/manifest.json >/dev/null || fail "the merged manifest does not verify"
echo "ok: $jobs Slurm array tasks (4 tiles x 2 ranges) merged into the single-process bake's bytes"
