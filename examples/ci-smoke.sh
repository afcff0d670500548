#!/usr/bin/env bash
# Smoke run of the perching mission, called by .ci/run from the repository root: the five
# families fly the paper's experiment (Table I printed, five CSV traces, summary.json and three
# PNG figures written), a configuration file printed and read back to the same run, then a
# 4-mission sweep run whole and as two shards whose merge must give
# the unsharded report byte for byte. About 10 s once the release build is warm.
set -euo pipefail
cd "$(dirname "$0")/.."

tmp=$(mktemp -d "${TMPDIR:-/tmp}/perching-mission-smoke.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

cargo build --release -p perching-mission --bin mission
mission=(cargo run --quiet --release -p perching-mission --bin mission --)

echo "--- mission (all five families) into $tmp/run"
"${mission[@]}" --out "$tmp/run" 2>&1 | tee "$tmp/run.txt"
grep -q "Table I" "$tmp/run.txt" || { echo "smoke: no Table I in the output" >&2; exit 1; }
if grep -q "figures skipped" "$tmp/run.txt"; then
  echo "smoke: no figures (the PNGs need a TrueType font: apt-get install fonts-dejavu-core)" >&2
  exit 1
fi
for f in trace-pid.csv trace-standard-ehgo.csv trace-cascaded-ehgo.csv \
  trace-filtered-cascaded-ehgo.csv trace-low-power-ehgo.csv summary.json \
  fig7_attitude_impact.png fig8_position_wind.png fig9_trajectory.png; do
  [ -s "$tmp/run/$f" ] || { echo "smoke: $tmp/run/$f is missing or empty" >&2; exit 1; }
done

echo "--- --print-config read back by --config flies the same mission"
"${mission[@]}" --print-config --seed 3 --controllers pid > "$tmp/a.toml"
"${mission[@]}" --config "$tmp/a.toml" --no-plots --out "$tmp/by-file" > "$tmp/by-file.txt"
"${mission[@]}" --seed 3 --controllers pid --no-plots --out "$tmp/by-flags" > "$tmp/by-flags.txt"
cmp "$tmp/by-file/trace-pid.csv" "$tmp/by-flags/trace-pid.csv"
cmp "$tmp/by-file/summary.json" "$tmp/by-flags/summary.json"

echo "--- sweep: 4 missions whole, then as shards 0/2 and 1/2, merged"
"${mission[@]}" sweep --missions 4 --out "$tmp/whole" >/dev/null
"${mission[@]}" sweep --missions 4 --shard 0/2 --out "$tmp/shards" >/dev/null
"${mission[@]}" sweep --missions 4 --shard 1/2 --out "$tmp/shards" >/dev/null
"${mission[@]}" merge "$tmp/shards/records-0-of-2.csv" "$tmp/shards/records-1-of-2.csv" \
  --out "$tmp/shards"
cmp "$tmp/whole/report.txt" "$tmp/shards/report.txt"
cmp "$tmp/whole/records-0-of-1.csv" "$tmp/shards/records-merged.csv"
echo "--- pareto (5 families x 3 ratios x 1 seed) and robustness (5 x 2 x 2 x 1)"
"${mission[@]}" pareto --points 3 --seeds 1 --out "$tmp/pareto" | tail -3
for f in pareto.csv pareto.txt pareto.png; do
  [ -s "$tmp/pareto/$f" ] || { echo "smoke: $tmp/pareto/$f is missing or empty" >&2; exit 1; }
done
"${mission[@]}" robustness --seeds 1 --mass-ratios 1,2.5 --inertia-ratios 1,0.4 \
  --position-sensor lio --out "$tmp/robustness" | tail -3
for f in robustness.csv robustness.txt robustness.png; do
  [ -s "$tmp/robustness/$f" ] || { echo "smoke: $tmp/robustness/$f is missing or empty" >&2; exit 1; }
done
echo "--- robustness on the user's own seeds: the report and the CSV name them"
"${mission[@]}" robustness --seeds 9001-9040 --batch 0 --mass-ratios 1.5 --inertia-ratios 1 \
  --out "$tmp/own-seeds" > "$tmp/own-seeds.txt"
grep -q "seeds 9001-9040" "$tmp/own-seeds.txt"
grep -q '"9001-9040"' "$tmp/own-seeds/robustness-cells.csv"
tail -4 "$tmp/own-seeds.txt"
echo "--- a held-out seed that was tuned on is refused"
if "${mission[@]}" pareto --seeds 101-110 --out "$tmp/refused" 2> "$tmp/refused.txt"; then
  echo "pareto --seeds 101-110 was accepted" >&2
  exit 1
fi
grep -q "shared: 101-106" "$tmp/refused.txt"
"${mission[@]}" pull-test --out "$tmp/lab" >/dev/null
"${mission[@]}" objects --out "$tmp/lab" >/dev/null
"${mission[@]}" closure --out "$tmp/lab" >/dev/null
echo "--- impact (2 families x rigid and four branches x 1 offset x 1 speed)"
"${mission[@]}" impact --controllers pid,cascaded --offsets 0 --speeds 0.25 --out "$tmp/impact" | tail -3
for f in impact.csv impact.txt impact.png; do
  [ -s "$tmp/impact/$f" ] || { echo "smoke: $tmp/impact/$f is missing or empty" >&2; exit 1; }
done
echo "smoke: mission, configuration round trip, sharded sweep, pareto, robustness, impact and the mechanism experiments OK"
