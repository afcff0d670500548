#!/usr/bin/env bash
# The merge job: runs after every shard succeeded and writes the study's report, CSV and
# figures from the shards' record files, byte for byte what the unsharded run writes.
#
#   id=$(sbatch --parsable --array=0-15 ... study-shards.sbatch)
#   sbatch --dependency=afterok:$id --export=ALL,MISSION=...,OUT=...,STUDY=... study-merge.sbatch
#SBATCH --job-name=mission-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=%x-%j.out
set -euo pipefail
: "${MISSION:?the mission binary}" "${OUT:?the output folder of the shards}" "${STUDY:?the study and its options}"
study_name=${STUDY%% *}
shopt -s nullglob
records=("$OUT"/records-"$study_name"-*-of-*.csv)
[ ${#records[@]} -gt 0 ] || { echo "no record files in $OUT" >&2; exit 1; }
# shellcheck disable=SC2086
exec "$MISSION" $STUDY --out "$OUT/merged" --merge "${records[@]}"
