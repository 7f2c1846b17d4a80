#!/usr/bin/env bash
#SBATCH --job-name=dnmm-sweep
#SBATCH --array=0-15
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.log
# A dnmm sweep as a Slurm job array: array task K runs shard K of the array's size. Submit from
# the repository's top level (Slurm runs a copy of this file, so the shard script is found from
# the submit directory), then merge once the array is done:
#   job=$(sbatch --parsable tools/cluster/slurm-sweep.sbatch --scenario bounded-orientation \
#         --engine physical --draws 200 --seed 1 --set 'arm.initial_joints_rad[0]=-3.14159..3.14159')
#   sbatch --dependency=afterok:$job --wrap 'dnmm sweep merge parts/part-*.csv --out all.csv'
set -euo pipefail
exec "${SLURM_SUBMIT_DIR:-.}/tools/cluster/dnmm-shard.sh" "$@"
