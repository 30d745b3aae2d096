#!/usr/bin/env bash
# Submits a `maglev sweep` to Slurm as a job array of N shards and a merge
# job that runs when every shard has succeeded. Run it again with the same
# arguments after a failure: it submits only the shards whose report is
# missing, and a new merge.
#
#   deploy/slurm/submit.sh [options] -- SCENARIO [SWEEP ARGS...]
#
# Options:
#   --shards N      array tasks, one shard each [4]
#   --results DIR   shared directory; the sweep's files go to DIR/FINGERPRINT/ [results]
#   --maglev BIN    the maglev binary, on a path every node sees [maglev on PATH]
#   --cpus C        CPUs (worker threads) per shard [1]
#   --sbatch ARG    one more sbatch option for every job (repeatable),
#                   e.g. --sbatch --partition=compute --sbatch --time=02:00:00
#
# Prints one line per action, and last `ARRAY_JOB MERGE_JOB DIR` (ARRAY_JOB
# is `-` when no shard needed to run). Files in DIR/FINGERPRINT/:
#   shard-K-of-N.json   each shard's report (complete or absent)
#   merged.json         the merged report (what the unsharded sweep writes)
#   logs/               the jobs' output: shard-K.ARRAYJOB.out (progress
#                       lines, the shard's table), merge.JOB.out (what each
#                       shard contributed, the sweep's summary)
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
shards=4 results=results maglev=maglev cpus=1
extra=()
while [ "$#" -gt 0 ]; do
    case $1 in
    --shards) shards=$2; shift 2 ;;
    --results) results=$2; shift 2 ;;
    --maglev) maglev=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --sbatch) extra+=("$2"); shift 2 ;;
    --) shift; break ;;
    *) echo "submit.sh: unknown option $1 (the sweep's arguments go after --)" >&2; exit 2 ;;
    esac
done
if [ "$#" -lt 1 ]; then
    echo "usage: $0 [--shards N] [--results DIR] [--maglev BIN] [--cpus C] -- SCENARIO [SWEEP ARGS...]" >&2
    exit 2
fi
case $shards in
'' | *[!0-9]* | 0) echo "submit.sh: --shards $shards: not a positive integer" >&2; exit 2 ;;
esac
maglev=$(command -v "$maglev") || { echo "submit.sh: $maglev: not found" >&2; exit 2; }

# The sweep's fingerprint names its directory: shards of another sweep
# (other scenario text or options) can never land beside these. It also
# checks the arguments before anything is queued.
fingerprint=$("$maglev" sweep "$@" --print-fingerprint)
dir=$(mkdir -p "$results/$fingerprint/logs" && cd "$results/$fingerprint" && pwd)

missing=()
for ((k = 0; k < shards; k++)); do
    if ! grep -qs "\"fingerprint\": \"$fingerprint\"" "$dir/shard-$k-of-$shards.json"; then
        missing+=("$k")
    fi
done
echo "sweep $fingerprint: $((shards - ${#missing[@]})) of $shards shards done, in $dir"

dependency=()
array_job=-
if [ "${#missing[@]}" -gt 0 ]; then
    list=$(IFS=,; echo "${missing[*]}")
    array_job=$(sbatch --parsable "${extra[@]}" --array="$list" --cpus-per-task="$cpus" \
        --output="$dir/logs/shard-%a.%A.out" "$here/maglev-shard.sbatch" \
        "$maglev" "$dir" "$shards" "$@")
    array_job=${array_job%%;*}
    echo "submitted shards $list as array job $array_job"
    dependency=(--dependency="afterok:$array_job" --kill-on-invalid-dep=yes)
fi
merge_job=$(sbatch --parsable "${extra[@]}" "${dependency[@]}" \
    --output="$dir/logs/merge.%j.out" "$here/maglev-merge.sbatch" "$maglev" "$dir" "$shards")
merge_job=${merge_job%%;*}
echo "submitted the merge as job $merge_job (after the shards succeed)"
echo "$array_job $merge_job $dir"
