#!/usr/bin/env bash
# Records the mission's golden outputs: every table, report, record file and trace that the
# `mission` commands below write, with the lines that report wall time removed. The files in
# `examples/tests/data/golden/` are what `tests/golden.rs` compares against byte for byte.
#
#   bash examples/tests/golden/record.sh DIR          # record into DIR (e.g. to compare)
#   bash examples/tests/golden/record.sh --bless      # re-record examples/tests/data/golden/
#
# Re-bless only for a change that is meant to move the mission's numbers, and say in the
# commit which figures moved and why.
set -euo pipefail
cd "$(dirname "$0")/../../.."
if [ "${1:-}" = "--bless" ]; then
  dest=examples/tests/data/golden
else
  dest="${1:?usage: record.sh DIR | --bless}"
fi
mission="${MISSION_BIN:-}"
if [ -z "$mission" ]; then
  cargo build --quiet --release -p perching-mission --bin mission
  mission=target/release/mission
fi
rm -rf "$dest" && mkdir -p "$dest"
scratch=$(mktemp -d "${TMPDIR:-/tmp}/golden.XXXXXX")
trap 'rm -rf "$scratch"' EXIT

# Wall times, thread counts and output paths are not outputs of the model.
strip() { grep -viE '([0-9.]+ s;|missions/s| s$|^figures?( skipped)?:)' || true; }

while IFS='|' read -r name args; do
  [ -z "$name" ] && continue
  # shellcheck disable=SC2086
  "$mission" $args --out "$scratch/$name" > "$scratch/$name.stdout" 2>/dev/null
  sed "s#$scratch/$name#OUT#g" "$scratch/$name.stdout" | strip > "$dest/$name.stdout.txt"
  # Figures are not compared (their pixels follow the fonts); a file over 64 KiB is kept as
  # its SHA-256 only, so that re-blessing does not grow the repository by megabytes.
  for f in "$scratch/$name"/*; do
    case "$f" in *.png) continue ;; esac
    [ -f "$f" ] || continue
    target="$dest/$name.$(basename "$f")"
    if [ "$(stat -c %s "$f")" -gt 65536 ]; then
      sha256sum < "$f" | cut -d' ' -f1 > "$target.sha256"
    else
      cp "$f" "$target"
    fi
  done
done <<'LIST'
run|run --controllers pid,standard,cascaded --no-plots
run-observers|run --controllers filtered,low-power --seed 3 --noise-scale 0 --turbulence 0 --contact-offset 10 --position-sensor lio --no-plots
sweep|sweep --missions 5 --first-seed 9001 --controllers pid,standard,cascaded,filtered,low-power
faults|faults --seeds 1
tune|tune --controllers pid,cascaded --budget 6 --seeds 201-206 --batch 3
pareto|pareto --points 3 --seeds 1,2
robustness|robustness --seeds 1-4 --batch 2 --mass-ratios 1,2.5 --inertia-ratios 1,0.4
pull-test|pull-test
objects|objects
closure|closure
run-branch|run --controllers pid,standard,cascaded --perch branch --perch-diameter 35 --perch-length 1.2 --noise-scale 0 --turbulence 0 --no-plots
impact|impact --controllers pid,cascaded --offsets 0,10 --speeds 0.25 --seeds 201,202 --noise-scale 0 --turbulence 0
LIST
echo "golden outputs in $dest:"
ls "$dest" | wc -l
