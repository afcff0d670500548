#!/usr/bin/env bash
# The same sharded study as slurm-smoke.sh on one host with GNU parallel: 3 shards at once,
# then the merge, compared byte for byte with the unsharded run.
#
#   bash examples/cluster/parallel-smoke.sh [path/to/mission]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
mission=$(realpath "${1:-$root/target/release/mission}")
command -v parallel >/dev/null || {
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -q >/dev/null
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q parallel >/dev/null
}
work=$(mktemp -d "${TMPDIR:-/tmp}/parallel-smoke.XXXXXX")
trap 'rm -rf "$work"' EXIT
study=(faults --controllers pid,standard --seeds 1)
"$mission" "${study[@]}" --out "$work/whole" >/dev/null
# The GNU parallel line (one shard per job slot; {} is the shard index):
parallel --will-cite --halt now,fail=1 "$mission" "${study[@]}" --threads 1 --shard {}/3 --out "$work/out" ::: 0 1 2 >/dev/null
"$mission" "${study[@]}" --out "$work/merged" --merge "$work"/out/records-faults-*-of-3.csv >/dev/null
for f in faults.txt faults.csv; do cmp "$work/whole/$f" "$work/merged/$f"; done
echo "parallel-smoke: 3 shards under GNU parallel merged: faults.txt and faults.csv byte-identical to the unsharded run"
