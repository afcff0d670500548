#!/usr/bin/env bash
# The instruction-count gates of the `benches` crate, for `.ci/run` (called from the repo root,
# works from anywhere). Installs what a fresh machine lacks, then:
#   1. the Cortex-M4F firmware under QEMU mps2-an386: instructions per hot path, fails on budgets;
#   2. the same firmware for the Cortex-M0 (soft float) under QEMU microbit, fails on budgets;
#   3. code size of the 6-channel tick (and of each firmware image);
#   4. host instruction counts under valgrind (iai-callgrind), fails on budgets;
#   5. the same in the `downstream` profile (what a dependent crate's release build gets), own budgets.
# Host nanoseconds (criterion) are not run here: they are noise on a shared machine.
set -euo pipefail

IAI_RUNNER_VERSION=0.16.1 # must equal the iai-callgrind dev-dependency (Cargo.toml: "=0.16.1")
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
FIRMWARE="$ROOT/benches/firmware"
SECONDS=0
say() { echo "== benches/ci.sh [${SECONDS}s] $*"; }

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

# ------------------------------------------------------------------------------ tools
missing=()
command -v qemu-system-arm >/dev/null 2>&1 || missing+=(qemu-system-arm)
command -v valgrind >/dev/null 2>&1 || missing+=(valgrind)
if [ "${#missing[@]}" -gt 0 ]; then
    say "apt-get install ${missing[*]}"
    as_root apt-get update -qq
    DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -qq "${missing[@]}" >/dev/null
fi
say "rustup: thumb targets and llvm-tools"
rustup target add thumbv7em-none-eabihf thumbv6m-none-eabi >/dev/null 2>&1 ||
    rustup target add thumbv7em-none-eabihf thumbv6m-none-eabi
rustup component add llvm-tools >/dev/null 2>&1 || rustup component add llvm-tools
if ! cargo install --list | grep -q "^iai-callgrind-runner v${IAI_RUNNER_VERSION}:"; then
    say "cargo install iai-callgrind-runner ${IAI_RUNNER_VERSION}"
    cargo install --locked iai-callgrind-runner --version "${IAI_RUNNER_VERSION}"
fi
LLVM_BIN="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin"

# ------------------------------------------------------------------ emulated Cortex-M
# The runners in benches/firmware/.cargo/config.toml wrap QEMU in `timeout`; the firmware exits
# through semihosting, non-zero on a budget overrun, a panic or a HardFault.
say "Cortex-M4F firmware (thumbv7em-none-eabihf, QEMU mps2-an386, -icount shift=0)"
(cd "$FIRMWARE" && cargo run --release --target thumbv7em-none-eabihf </dev/null)
say "Cortex-M0 firmware (thumbv6m-none-eabi, soft float, QEMU microbit, -icount shift=0)"
(cd "$FIRMWARE" && cargo run --release --target thumbv6m-none-eabi </dev/null)

say "code size"
for target in thumbv7em-none-eabihf thumbv6m-none-eabi; do
    elf="$FIRMWARE/target/$target/release/bench-firmware"
    echo "-- $target"
    "$LLVM_BIN/llvm-size" "$elf"
    command -v python3 >/dev/null 2>&1 && python3 "$ROOT/benches/scripts/codesize.py" "$LLVM_BIN" "$elf" \
        "concrete::tick6_f32>Workload" --list
done

# ------------------------------------------------------------------------------ host
say "host instruction counts (valgrind, iai-callgrind ${IAI_RUNNER_VERSION})"
(cd "$ROOT" && cargo bench -p benches --bench instructions </dev/null)
# The same benches as a dependent crate's default release build compiles them (no LTO, 16
# codegen units: `[profile.downstream]` in the root Cargo.toml), against their own budgets (the
# second column in benches/instructions.rs, picked from the binary's profile directory). Their
# own iai home, so that iai's "old" column compares with the last downstream run, not release.
say "host instruction counts, downstream profile (no LTO, 16 codegen units)"
(cd "$ROOT" && cargo bench -p benches --bench instructions --profile downstream -- \
    --home="$ROOT/target/iai-downstream" </dev/null)

say "done"
