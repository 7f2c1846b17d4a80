#!/usr/bin/env bash
# One shard of a `dnmm sweep` as a task of a batch system. The shard's index and count come from
# a Slurm job array (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT; the
# array must be contiguous, e.g. --array=0-15) or from a Kubernetes indexed job
# (JOB_COMPLETION_INDEX of DNMM_SHARDS, which must equal the job's completions). To run some
# shards of a Slurm sweep again, give the whole sweep's split: DNMM_SHARDS=16 DNMM_FIRST_TASK=0
# sbatch --array=5,9 … (the index is then SLURM_ARRAY_TASK_ID - DNMM_FIRST_TASK of DNMM_SHARDS).
# Arguments: those of `dnmm sweep`, but --out, --shard and --jobs. The part is written to
# $DNMM_PARTS/part-K.csv (default ./parts); when every task is done:
#   dnmm sweep merge parts/part-*.csv --out all.csv
# DNMM names the binary (default: dnmm on PATH), DNMM_JOBS the runs at once (default 1).
set -euo pipefail
if [ -n "${SLURM_ARRAY_TASK_ID:-}" ]; then
    if [ -n "${DNMM_SHARDS:-}" ]; then
        index=$((SLURM_ARRAY_TASK_ID - ${DNMM_FIRST_TASK:-${SLURM_ARRAY_TASK_MIN:-0}}))
        count=$DNMM_SHARDS
    else
        min=${SLURM_ARRAY_TASK_MIN:-0}
        count=${SLURM_ARRAY_TASK_COUNT:?Slurm did not set SLURM_ARRAY_TASK_COUNT}
        span=$(( ${SLURM_ARRAY_TASK_MAX:-$((min + count - 1))} - min + 1 ))
        if [ "$span" -ne "$count" ]; then
            echo "dnmm-shard.sh: the array is not contiguous ($count tasks over IDs $min..$((min + span - 1))): set DNMM_SHARDS (and DNMM_FIRST_TASK) to the sweep's split" >&2
            exit 2
        fi
        index=$((SLURM_ARRAY_TASK_ID - min))
    fi
elif [ -n "${JOB_COMPLETION_INDEX:-}" ]; then
    index=$JOB_COMPLETION_INDEX
    count=${DNMM_SHARDS:?set DNMM_SHARDS to the completions of the indexed job}
else
    echo "dnmm-shard.sh: neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX is set: run it as a Slurm array task or in a Kubernetes indexed job" >&2
    exit 2
fi
parts=${DNMM_PARTS:-parts}
mkdir -p "$parts"
exec "${DNMM:-dnmm}" sweep "$@" --shard "$index/$count" --jobs "${DNMM_JOBS:-1}" --quiet \
    --out "$parts/part-$index.csv"
