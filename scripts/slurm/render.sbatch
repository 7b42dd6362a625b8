#!/usr/bin/env bash
#SBATCH --job-name=relief-part
# One part of a frame split across a Slurm job array (README: "Rendering a frame across a
# cluster"; submit.sh submits it). Array task i of K renders passes
# [floor(i*SPP/K), floor((i+1)*SPP/K)) of the SPP-sample render, with the whole render's random
# numbers, to PARTS_DIR/part_i.exr; merge.sbatch adds the parts.
#
#   sbatch --array=0-(K-1) render.sbatch RELIEF SPP PARTS_DIR [relief render arguments...]
#
# RELIEF is the relief binary (the same build on every node: a different build can give other
# pixels, and merge refuses parts whose settings hash differs). The render arguments must not hold
# --spp, --passes or -o: this script sets them. Threads: SLURM_CPUS_PER_TASK when Slurm sets it
# (relief would otherwise use every core of the node); the thread count never changes the pixels.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "render.sbatch: usage: render.sbatch RELIEF SPP PARTS_DIR [relief render arguments...]" >&2
  exit 2
fi
relief="$1" spp="$2" parts_dir="$3"
shift 3
: "${SLURM_ARRAY_TASK_ID:?render.sbatch: not an array task (submit with sbatch --array=0-N)}"
min="${SLURM_ARRAY_TASK_MIN:-0}"
count="${SLURM_ARRAY_TASK_COUNT:-$(( ${SLURM_ARRAY_TASK_MAX:?} - min + 1 ))}"
index=$(( SLURM_ARRAY_TASK_ID - min ))
first=$(( index * spp / count ))
end=$(( (index + 1) * spp / count ))
if [ "$end" -le "$first" ]; then
  echo "render.sbatch: task $index of $count has no passes (SPP $spp < $count parts)" >&2
  exit 2
fi
threads=()
[ -n "${SLURM_CPUS_PER_TASK:-}" ] && threads=(--threads "$SLURM_CPUS_PER_TASK")
echo "render.sbatch: task $index of $count: passes $first..$(( end - 1 )) of $spp on $(hostname)"
exec "$relief" render "$@" "${threads[@]}" --spp "$spp" --passes "$first:$(( end - first ))" \
  -o "$parts_dir/part_$index.exr"
