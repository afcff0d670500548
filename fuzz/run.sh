#!/usr/bin/env bash
# Runs every cargo-fuzz target of the fuzz project (fuzz/) for a short bounded time.
# Called by .ci/run. Needs a nightly toolchain (libFuzzer's sanitizer flags); without one it
# says so and exits 0. Usage: fuzz/run.sh [seconds per target, default 20]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
if ! rustup toolchain list | grep -q '^nightly'; then
  echo "fuzz: no nightly toolchain on this machine: the fuzz targets were NOT run"
  exit 0
fi
if ! command -v cargo-fuzz >/dev/null 2>&1; then
  cargo install --locked cargo-fuzz
fi
for target in $(cargo +nightly fuzz list --fuzz-dir fuzz); do
  echo "--- fuzz $target for ${seconds} s"
  cargo +nightly fuzz run --fuzz-dir fuzz "$target" -- \
    -max_total_time="$seconds" -rss_limit_mb=2048 2>&1 | tail -3
done
echo "fuzz: every target ran ${seconds} s without a crash"
