#!/bin/bash
# The merge step of montecarlo.sbatch: run it after the array,
#   sbatch --dependency=afterok:$jid examples/slurm/merge.sbatch
# It refuses parts that are missing, repeated or of another study.
#SBATCH --job-name=hfm-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=hfm-merge-%j.log
set -euo pipefail
hfm=${HFM:-hfm}
"$hfm" merge parts/part-*.json -o "${HFM_OUT:-bands.csv}" --json > "${HFM_SUMMARY:-summary.json}"
echo "merged $(ls parts/part-*.json | wc -l) parts into ${HFM_OUT:-bands.csv} and ${HFM_SUMMARY:-summary.json}"
