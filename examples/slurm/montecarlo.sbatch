#!/bin/bash
# One shard of a Monte-Carlo study per task of a Slurm job array:
#
#   jid=$(sbatch --parsable --array=0-63 examples/slurm/montecarlo.sbatch)
#   sbatch --dependency=afterok:$jid examples/slurm/merge.sbatch
#
# Task I of the N tasks (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT) computes
# the runs i with i mod N = I and writes parts/part-I.json; merge.sbatch
# combines the N parts into what one process reports, bit for bit. The study
# is the command line below (the same on every task); change HFM_ARGS to run
# another. Each run's seed comes from (--seed, run index): N is free.
#SBATCH --job-name=hfm-montecarlo
#SBATCH --array=0-63
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
#SBATCH --output=hfm-montecarlo-%A_%a.log
set -euo pipefail
hfm=${HFM:-hfm}
args=${HFM_ARGS:-"montecarlo --runs 6400 --seed 1 --target 0.1,0"}
task=${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=0-63 $0}
tasks=${SLURM_ARRAY_TASK_COUNT:?run as a job array: sbatch --array=0-63 $0}
first=${SLURM_ARRAY_TASK_MIN:-0}
# Shards are counted from 0 over the tasks, whatever the array's first index.
shard=$((task - first))
mkdir -p parts
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# shellcheck disable=SC2086 # HFM_ARGS is a command line
"$hfm" $args --shard "$shard/$tasks" -o "parts/part-$shard.json"
