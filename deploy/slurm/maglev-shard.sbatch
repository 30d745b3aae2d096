#!/usr/bin/env bash
# One shard of a `maglev sweep`, as one task of a Slurm job array.
#
#   sbatch --array=0-3 maglev-shard.sbatch MAGLEV DIR N SCENARIO [SWEEP ARGS...]
#
# Task K runs `maglev sweep SCENARIO ... --shard K/N` and writes its report
# to DIR/shard-K-of-N.json atomically (a temporary file renamed into place),
# so a file that exists is complete. N is passed explicitly: a resubmission
# of some tasks (`--array=2`) has SLURM_ARRAY_TASK_COUNT=1, not N.
# `submit.sh` submits this script; see it for the whole sweep.
#
# Progress: log lines on standard error (the job's output file) and the
# latest one in the job's comment: `squeue -o "%.12i %.8T %.8M %k"`.
#
# A shard whose finished report of the same sweep is already in DIR is not
# run again (`--skip-done`). Exit status: 0 when the report is written or
# was already there (its cases may disagree: `--disagreement-ok`, the merge
# reports them), 130 when cancelled (no report), 2 on bad input.
#SBATCH --job-name=maglev-shard
#SBATCH --cpus-per-task=1
set -uo pipefail

if [ "$#" -lt 4 ]; then
    echo "usage: sbatch --array=K,... $0 MAGLEV DIR N SCENARIO [SWEEP ARGS...]" >&2
    exit 2
fi
maglev=$1 dir=$2 n=$3
shift 3
k=${SLURM_ARRAY_TASK_ID:?this script runs as a Slurm array task}
out="$dir/shard-$k-of-$n.json"
threads=${SLURM_CPUS_PER_TASK:-1}

# Each progress line also goes to the task's comment, for squeue. The task
# is named ARRAY_TASK: its own SLURM_JOB_ID may be the array's (the last
# task to start inherits it), and updating that would reach every task.
task="${SLURM_ARRAY_JOB_ID:-}_$k"
comment() {
    while IFS= read -r line; do
        printf '%s\n' "$line" >&2
        case $line in
        progress*)
            scontrol update JobId="$task" Comment="${line#progress }" \
                >/dev/null 2>&1 || true
            ;;
        esac
    done
}

"$maglev" sweep "$@" --shard "$k/$n" --out "$out" -j "$threads" \
    --skip-done --disagreement-ok \
    --progress log --progress-every "${MAGLEV_PROGRESS_EVERY:-30}" \
    2> >(comment)
status=$?
wait
exit "$status"
