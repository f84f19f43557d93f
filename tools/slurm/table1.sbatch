#!/usr/bin/env bash
#SBATCH --job-name=dock6d-table1
# Table I on a Slurm cluster: a job array with one shard of the batch a task
# (`dock6d batch ... --shard K/N`), then a job that merges the shards
# (`dock6d merge`) once every task has ended. docs/cluster.md.
#
#   tools/slurm/table1.sbatch [BATCH OPTIONS...]   # from the repository, on the submit host
#
# Run so (not through sbatch), it submits the array and the merge job and
# prints their ids; Slurm then runs this same file as each array task and as
# the merge job. BATCH OPTIONS go to every shard's `dock6d batch` (--runs,
# --noise, --seed-base, --world, --faults, --build-seed, ...). Settings, from
# the environment:
#
#   SHARDS=10                                 array tasks, one shard each
#   OUT=out/table1-slurm                      the merged batch; shard K in OUT/shard-K,
#                                             Slurm's logs in OUT/slurm/
#   DOCK6D=build/dock6d                       the binary (on a file system the nodes share)
#   MISSION=missions/dock.yaml
#   SCENARIOS=missions/scenarios/table1.yaml
#   SBATCH_ARGS=""                            more sbatch options for the array, e.g.
#                                             "--cpus-per-task=4 --time=1:00:00 --partition=short"
#
# A task runs its shard with --jobs set to its CPUs (SLURM_CPUS_PER_TASK, 1
# when not given). A task that finds its shard folder already started (a
# requeued or resubmitted task) finishes it with --resume. Runs that fail
# are results, not errors: a task or the merge exits non-zero only on bad
# input, a crash of dock6d itself or a shard stopped before it finished,
# and the merge refuses (exit 2, the reason in OUT/slurm/merge.out) when a
# shard is missing or unfinished.
set -uo pipefail

shards="${SHARDS:-10}"
out="${OUT:-out/table1-slurm}"
mission="${MISSION:-missions/dock.yaml}"
scenarios="${SCENARIOS:-missions/scenarios/table1.yaml}"

# A dock6d exit code as a Slurm job's: 1 (some runs failed) is a result.
finish() { local code="$1"; ((code == 1)) && code=0; exit "$code"; }

if [[ -n "${SLURM_ARRAY_TASK_ID:-}" && -z "${DOCK6D_SLURM_STEP:-}" ]]; then
  k="$SLURM_ARRAY_TASK_ID"
  dir="$out/shard-$k"
  where=(--out "$dir")
  [[ -f "$dir/batch.json" ]] && where=(--resume "$dir")
  "${DOCK6D:-build/dock6d}" batch "$mission" --scenarios "$scenarios" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "$k/$shards" "${where[@]}" "$@"
  code=$?
  # Stopped by a signal: the shard has not finished (its batch.json has no
  # wall time), so the task has not either.
  if ((code == 1)) && grep -q '"wall_time_s": null' "$dir/batch.json" 2>/dev/null; then
    echo "table1.sbatch: shard $k/$shards stopped before it finished; run the task again to finish it" >&2
    exit 1
  fi
  finish "$code"
fi

if [[ "${DOCK6D_SLURM_STEP:-}" == merge ]]; then
  dirs=()
  for ((k = 1; k <= shards; ++k)); do dirs+=("$out/shard-$k"); done
  "${DOCK6D:-build/dock6d}" merge "${dirs[@]}" --out "$out"
  finish $?
fi

# The submit host: check, then submit the array and the merge after it.
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "table1.sbatch: SHARDS=$shards is not a whole number >= 1" >&2; exit 2; }
bin="${DOCK6D:-build/dock6d}"
[[ -x "$bin" ]] || { echo "table1.sbatch: $bin is not an executable (build it, or set DOCK6D)" >&2; exit 2; }
for f in "$mission" "$scenarios"; do
  [[ -f "$f" ]] || { echo "table1.sbatch: $f: no such file" >&2; exit 2; }
done
command -v sbatch >/dev/null || { echo "table1.sbatch: sbatch not found (is this a Slurm submit host?)" >&2; exit 2; }
export DOCK6D="$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")"
export SHARDS="$shards" OUT="$out" MISSION="$mission" SCENARIOS="$scenarios"
mkdir -p "$out/slurm"
# shellcheck disable=SC2086  # SBATCH_ARGS is a list of options
array="$(sbatch --parsable --array="1-$shards" --output="$out/slurm/shard-%a.out" \
  ${SBATCH_ARGS:-} "$0" "$@")" || { echo "table1.sbatch: sbatch refused the array" >&2; exit 2; }
array="${array%%;*}"
merge="$(DOCK6D_SLURM_STEP=merge sbatch --parsable --job-name=dock6d-table1-merge \
  --dependency="afterany:$array" --output="$out/slurm/merge.out" "$0" "$@")" \
  || { echo "table1.sbatch: sbatch refused the merge job" >&2; scancel "$array"; exit 2; }
merge="${merge%%;*}"
echo "table1.sbatch: array job $array ($shards shards in $out/shard-K), merge job $merge ($out/results.csv, $out/summary.md)"
