#!/usr/bin/env bash
# Joins the shard reports of one sweep: DIR/shard-*-of-N.json -> DIR/merged.json.
#
#   sbatch --dependency=afterok:ARRAY_JOB --kill-on-invalid-dep=yes \
#       maglev-merge.sbatch MAGLEV DIR N
#
# `maglev merge` refuses an incomplete or mixed set and names the shards
# to rerun; it prints what each shard contributed (host, wall time, cases
# per core-second) and the sweep's summary to this job's output file.
#
# Exit status (maglev merge's): 0 when every case agrees, 1 when some
# disagree (the merged report is written; its summary names them), 2 when
# shards are missing or mixed (nothing written).
#SBATCH --job-name=maglev-merge
#SBATCH --cpus-per-task=1
set -uo pipefail

if [ "$#" -ne 3 ]; then
    echo "usage: sbatch $0 MAGLEV DIR N" >&2
    exit 2
fi
maglev=$1 dir=$2 n=$3
shopt -s nullglob
shards=("$dir"/shard-*-of-"$n".json)
if [ "${#shards[@]}" -eq 0 ]; then
    echo "$dir: no shard reports (shard-*-of-$n.json)" >&2
    exit 2
fi
exec "$maglev" merge "${shards[@]}" --out "$dir/merged.json"
