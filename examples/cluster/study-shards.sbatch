#!/usr/bin/env bash
# One shard of a study per array task: `mission --shard env` reads SLURM_ARRAY_TASK_ID,
# SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT and flies its share of the missions.
#
#   sbatch --array=0-15 --export=ALL,MISSION=target/release/mission,OUT=out/robustness,STUDY="robustness --batch 0" study-shards.sbatch
#
# MISSION: the mission binary; OUT: a folder every node sees (the record files land there);
# STUDY: the study and its options, the same for every shard and for the merge.
#SBATCH --job-name=mission-shard
#SBATCH --cpus-per-task=2
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
: "${MISSION:?the mission binary}" "${OUT:?a shared output folder}" "${STUDY:?the study and its options}"
# shellcheck disable=SC2086
exec "$MISSION" $STUDY --threads "${SLURM_CPUS_PER_TASK:-1}" --shard env --out "$OUT"
