#!/usr/bin/env bash
# Renders one frame across a Slurm cluster: a job array of K parts (render.sbatch), then a merge
# job that runs once every part succeeded (merge.sbatch, --dependency=afterok). README: "Rendering
# a frame across a cluster".
#
#   scripts/slurm/submit.sh [options] SCENE OUT.{exr,png} [-- relief render arguments...]
#
#   SCENE            a scene file, or - for the built-in demo (then e.g. -- --demo surfaces)
#   --parts K        array tasks (default 4); each renders about SPP/K passes
#   --spp N          samples per pixel of the whole frame (default 64, relief's default)
#   --relief PATH    the relief binary the nodes run (default: relief on PATH), made absolute
#   --parts-dir DIR  where the part EXRs go (default: a new OUT.parts.XXXXXX beside OUT); on a
#                    filesystem every node sees
#   --sbatch ARG     passed to both sbatch calls (repeatable), e.g. --sbatch --partition=gpu
#   --merge ARG      passed to relief merge (repeatable), e.g. --merge --tonemap --merge aces
#   --wait           wait for the merge job to end: exit 0 when it completed, 1 otherwise
#
# Prints the array and merge job ids. Every path is taken relative to the submitting folder,
# which is the jobs' working folder too (sbatch's default).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
usage() { echo "usage: submit.sh [--parts K] [--spp N] [--relief PATH] [--parts-dir DIR] [--sbatch ARG]... [--merge ARG]... [--wait] SCENE OUT [-- relief render arguments...]" >&2; exit 2; }
fail() { echo "submit.sh: $*" >&2; exit 2; }
parts=4 spp=64 relief="" parts_dir="" wait=0
sbatch_args=() merge_args=() positional=() render_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --parts) parts="${2:?}"; shift 2 ;;
    --spp) spp="${2:?}"; shift 2 ;;
    --relief) relief="${2:?}"; shift 2 ;;
    --parts-dir) parts_dir="${2:?}"; shift 2 ;;
    --sbatch) sbatch_args+=("${2:?}"); shift 2 ;;
    --merge) merge_args+=("${2:?}"); shift 2 ;;
    --wait) wait=1; shift ;;
    --) shift; render_args=("$@"); break ;;
    -h|--help) usage ;;
    -?*) fail "unknown option $1" ;;
    *) positional+=("$1"); shift ;;
  esac
done
[ ${#positional[@]} -eq 2 ] || usage
scene="${positional[0]}" out="${positional[1]}"
[[ "$parts" =~ ^[1-9][0-9]*$ ]] || fail "--parts: expected a positive whole number, got '$parts'"
[[ "$spp" =~ ^[1-9][0-9]*$ ]] || fail "--spp: expected a positive whole number, got '$spp'"
[ "$parts" -le "$spp" ] || fail "--parts $parts is more than --spp $spp: every part needs at least one pass"
for a in "${render_args[@]}"; do
  case "$a" in
    --spp|--spp=*|--passes|--passes=*|-o|--output|--output=*) fail "relief render arguments must not set $a (submit.sh sets --spp, --passes and -o)" ;;
  esac
done
case "$out" in *.exr|*.png|*.EXR|*.PNG) ;; *) fail "$out: the output must be .exr or .png" ;; esac
[ -n "$relief" ] || relief="$(command -v relief || true)"
[ -n "$relief" ] || fail "no relief on PATH; give --relief PATH"
[ -x "$relief" ] || fail "$relief: not an executable"
relief="$(cd "$(dirname "$relief")" && pwd)/$(basename "$relief")"
if [ "$scene" != "-" ]; then
  [ -f "$scene" ] || fail "$scene: no such scene file"
  render_args=("$scene" "${render_args[@]}")
fi
if [ -z "$parts_dir" ]; then
  parts_dir="$(mktemp -d "$out.parts.XXXXXX")"
else
  mkdir -p "$parts_dir"
  shopt -s nullglob
  stale=("$parts_dir"/part_*.exr)
  [ ${#stale[@]} -eq 0 ] || fail "$parts_dir already holds part_*.exr files (from another render?); remove them or pick another --parts-dir"
fi
array_id="$(sbatch --parsable "${sbatch_args[@]}" --array="0-$((parts - 1))" --output="$parts_dir/slurm-%A_%a.out" \
  "$here/render.sbatch" "$relief" "$spp" "$parts_dir" "${render_args[@]}")"
array_id="${array_id%%;*}"  # --parsable prints "id;cluster" on multi-cluster setups
echo "submit.sh: array job $array_id: $parts parts of $spp samples per pixel into $parts_dir"
merge_id="$(sbatch --parsable "${sbatch_args[@]}" --dependency="afterok:$array_id" --kill-on-invalid-dep=yes \
  --output="$parts_dir/slurm-merge-%j.out" "$here/merge.sbatch" "$relief" "$parts_dir" "$out" "${merge_args[@]}")"
merge_id="${merge_id%%;*}"
echo "submit.sh: merge job $merge_id into $out once every part succeeded"
[ "$wait" = 1 ] || exit 0
# Poll the merge job's state (sbatch --wait exits 0 for a job cancelled before it ran, as the
# merge is when a part fails). scontrol keeps a finished job for MinJobAge (300 s by default).
while :; do
  state="$(scontrol show job -o "$merge_id" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 || true)"
  case "$state" in
    PENDING|CONFIGURING|RUNNING|COMPLETING|SUSPENDED|REQUEUED|RESIZING|"") ;;
    COMPLETED) echo "submit.sh: merged into $out"; exit 0 ;;
    *) echo "submit.sh: merge job $merge_id ended $state (a part failed?); logs in $parts_dir" >&2; exit 1 ;;
  esac
  [ -n "$state" ] || { scontrol show job "$merge_id" >/dev/null 2>&1 || { echo "submit.sh: merge job $merge_id is unknown to Slurm" >&2; exit 1; }; }
  sleep 1
done
