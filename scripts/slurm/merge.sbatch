#!/usr/bin/env bash
#SBATCH --job-name=relief-merge
# Merges the parts render.sbatch wrote (submit.sh runs it after the array, --dependency=afterok):
#
#   sbatch merge.sbatch RELIEF PARTS_DIR OUT.{exr,png} [relief merge arguments...]
#
# relief merge checks that the parts come from one render and that none overlap, and refuses to
# write an image with passes missing (unless --allow-missing is among the arguments).
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "merge.sbatch: usage: merge.sbatch RELIEF PARTS_DIR OUT [relief merge arguments...]" >&2
  exit 2
fi
relief="$1" parts_dir="$2" out="$3"
shift 3
shopt -s nullglob
parts=("$parts_dir"/part_*.exr)
if [ ${#parts[@]} -eq 0 ]; then
  echo "merge.sbatch: $parts_dir: no part_*.exr files" >&2
  exit 1
fi
exec "$relief" merge "${parts[@]}" -o "$out" "$@"
