#!/bin/bash
# One `evoi simulate` study split over a Slurm job array, one shard per task, then merged into
# the files one unsharded run writes (docs/CLUSTER.md):
#
#   jid=$(sbatch --parsable --array=1-8 examples/cluster/simulate.sbatch)
#   sbatch --dependency=afterok:$jid examples/cluster/simulate.sbatch merge
#
# Edit STUDY (the domain file and every option of the study) once: the shards and the merge
# must see the same ones, and the merge refuses shards of other options. The shards go to
# $STUDY_DIR/shards, the merged study to $STUDY_DIR/study (default: ./evoi-study).
#SBATCH --job-name=evoi-study
#SBATCH --cpus-per-task=2
#SBATCH --output=evoi-study-%A_%a.log
set -euo pipefail

STUDY=(examples/domains/rock-collection.toml --k 2 --methods greedy,random --seeds 4 --rounds 3 --beta 2)
dir=${STUDY_DIR:-evoi-study}

if [ "${1:-}" = merge ]; then
    evoi simulate "${STUDY[@]}" --merge "$dir/shards" --out "$dir/study"
else
    : "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=1-N}" "${SLURM_ARRAY_TASK_COUNT:?}"
    evoi simulate "${STUDY[@]}" --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" \
        --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$dir/shards"
fi
