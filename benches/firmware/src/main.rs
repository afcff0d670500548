//! Counts the instructions of the workspace's hot paths on a Cortex-M core and fails on the
//! committed budgets.
//!
//! ```text
//! cd benches/firmware
//! cargo run --release                               # Cortex-M4F, QEMU mps2-an386
//! cargo run --release --target thumbv6m-none-eabi  # Cortex-M0 (soft float), QEMU microbit
//! ```
//!
//! **What is counted.** QEMU does not emulate the DWT cycle counter (CYCCNT reads 0). Run with
//! `-icount shift=0` (see `.cargo/config.toml`), virtual time advances exactly 1 ns per guest
//! instruction, so SysTick, clocked from the core clock (25 MHz on mps2-an386, 16 MHz on the
//! micro:bit), decrements once every 40 (62.5) instructions, deterministically. Every hot path
//! runs `ITERATIONS` times between two SysTick readings (wraps counted by the SysTick
//! exception); a loop of a known 2 instructions per iteration calibrates instructions per count,
//! and the same loop around an empty step ([`benches::Baseline`]) is subtracted. The figures are
//! **instructions per step** (the call included, loop and sample fetch excluded), not cycles.
//!
//! **On a board** (untested here): build with `--features dwt` to count cycles with the DWT
//! cycle counter instead (no calibration; the budgets then mean cycles and were not set for
//! them), and print through a debugger with semihosting.
//!
//! A HardFault (for instance FPU code on an FPU-less core), a panic or an unexpected exception
//! prints what happened and exits through semihosting with a failure code; QEMU runs under
//! `timeout` in case even that fails.
#![no_std]
#![no_main]

use core::sync::atomic::{AtomicU32, Ordering};

use benches::concrete::{self as c, Counter};
use cortex_m_rt::{ExceptionFrame, entry, exception};
use cortex_m_semihosting::{debug, hprintln};

/// The seed of every input table (the host benches use the same).
const SEED: u64 = 0x5EED_2024;
/// Steps per measurement (the table's warm-up passes are not counted).
const ITERATIONS: u32 = 2000;
/// Iterations of the calibration loop (2 instructions each; 10⁷ instructions is a whole
/// number of counts on both machines).
const CALIBRATION: u32 = 5_000_000;

/// The aims of the issue (reported, not gated): the 6-channel tick within 400 instructions,
/// the cascaded EHGO update within twice its arithmetic (10 flops per channel).
const AIM_TICK6: u64 = 400;
const AIM_CASCADED_PER_CHANNEL: u64 = 2 * 10;

// --------------------------------------------------------------------------------- counters

/// SysTick wraps since start (written only by the SysTick exception).
static WRAPS: AtomicU32 = AtomicU32::new(0);

const RELOAD: u32 = 0x00FF_FFFF;

#[cfg(not(feature = "dwt"))]
fn start_counter(p: &mut cortex_m::Peripherals) {
    use cortex_m::peripheral::syst::SystClkSource;
    p.SYST.set_clock_source(SystClkSource::Core);
    p.SYST.set_reload(RELOAD);
    p.SYST.clear_current();
    p.SYST.enable_interrupt();
    p.SYST.enable_counter();
    // The counter holds 0 until its first decrement loads the reload value: wait for that,
    // so that the first reading is not taken across the load.
    while cortex_m::peripheral::SYST::get_current() == 0 {}
    WRAPS.store(0, Ordering::SeqCst);
}

/// Counts since start (SysTick counts down; one wrap is `RELOAD + 1` counts).
#[cfg(not(feature = "dwt"))]
fn now() -> u64 {
    loop {
        let before = WRAPS.load(Ordering::SeqCst);
        let current = cortex_m::peripheral::SYST::get_current();
        let after = WRAPS.load(Ordering::SeqCst);
        if before == after {
            return u64::from(before) * u64::from(RELOAD + 1) + u64::from(RELOAD - current);
        }
    }
}

#[cfg(feature = "dwt")]
fn start_counter(p: &mut cortex_m::Peripherals) {
    p.DCB.enable_trace();
    p.DWT.enable_cycle_counter();
}

/// Cycles since start (CYCCNT wraps every 2³² cycles; a measurement here is far shorter).
#[cfg(feature = "dwt")]
fn now() -> u64 {
    u64::from(cortex_m::peripheral::DWT::cycle_count())
}

#[exception]
fn SysTick() {
    let wraps = WRAPS.load(Ordering::Relaxed);
    WRAPS.store(wraps.wrapping_add(1), Ordering::Relaxed);
}

#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    hprintln!(
        "HardFault: pc = {:#010x}, lr = {:#010x}",
        frame.pc(),
        frame.lr()
    );
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::bkpt();
    }
}

#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    hprintln!("unexpected exception {}", irqn);
    debug::exit(debug::EXIT_FAILURE);
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::bkpt();
    }
}

/// Exactly `2·n` instructions (plus the call): the calibration loop.
#[inline(never)]
fn spin(n: u32) {
    // SAFETY: a register-only countdown loop.
    unsafe {
        core::arch::asm!(
            "2:",
            "subs {0}, #1",
            "bne 2b",
            inout(reg) n => _,
            options(nomem, nostack),
        );
    }
}

/// Instructions (or cycles) per counter count, as a fraction `(numerator, denominator)`.
fn calibrate() -> (u64, u64) {
    if cfg!(feature = "dwt") {
        return (1, 1);
    }
    let t0 = now();
    spin(CALIBRATION);
    let counts = now() - t0;
    (2 * u64::from(CALIBRATION), counts.max(1))
}

// ------------------------------------------------------------------------------ the table

struct Meter {
    per_count: (u64, u64),
    baseline: u64,
    failed: u32,
    tick6_f32: u64,
    cascaded_f32_3: u64,
}

impl Meter {
    /// Milli-instructions per step from raw counts, the baseline subtracted.
    fn milli(&self, counts: u64) -> u64 {
        let (num, den) = self.per_count;
        counts.saturating_sub(self.baseline) * num * 1000 / (den * u64::from(ITERATIONS))
    }

    fn row(&mut self, name: &str, budget: u64, counter: Counter) -> u64 {
        let milli = self.milli(counter(SEED, ITERATIONS, now));
        let ok = milli <= budget * 1000;
        if !ok {
            self.failed += 1;
        }
        hprintln!(
            "| {:<26} | {:>8}.{:02} | {:>8} | {:<4} |",
            name,
            milli / 1000,
            (milli % 1000) / 10,
            budget,
            if ok { "ok" } else { "OVER" }
        );
        milli
    }
}

/// Committed budgets \[instructions per step\]: the measured count plus about 20 % headroom
/// (measured × 1.2, rounded up to 10; rustc 1.95, QEMU 7.2). Rebased after issue 16: the stated
/// input ranges (one range check per call) and the self-reset paths cost 14–44 % on the
/// observers and loops and 43 % on the rigid body's RK4 step; the hot-path issue (12) is where
/// they are to be won back. A budget is never lowered here, only raised to measured × 1.2.
#[cfg(not(cortex_m0))]
mod budget {
    pub(crate) const CORE: &str = "Cortex-M4F (QEMU mps2-an386), f32 on the FPU, f64 soft";
    pub(crate) const STAGE_1: u64 = 30; // measured 24.02 (was 23.00 before issue 16's range checks)
    pub(crate) const STAGE_3: u64 = 120; // measured 96.02 (was 97.02 before issue 16's range checks)
    pub(crate) const CASCADED_1: u64 = 101; // measured 84.02 (66.00 before issue 10's sealed Stage and first-measurement start; 52.02 before issue 16's range checks)
    pub(crate) const CASCADED_3: u64 = 310; // measured 252.00 (was 209.02 before issue 16's range checks)
    pub(crate) const CASCADED_F64_3: u64 = 5_340; // measured 4444.88 (was 4183.90 before issue 16's range checks)
    pub(crate) const STANDARD_1: u64 = 149; // measured 124.02 (100.00 before issue 10's first-measurement start; 79.02 before issue 16's range checks)
    pub(crate) const STANDARD_3: u64 = 360; // measured 297.02 (was 229.02 before issue 16's range checks)
    pub(crate) const FILTERED_1: u64 = 110; // measured 87.02 (was 71.02 before issue 16's range checks)
    pub(crate) const FILTERED_3: u64 = 380; // measured 310.02 (was 250.02 before issue 16's range checks)
    pub(crate) const LOW_POWER_1: u64 = 140; // measured 112.02 (was 95.02 before issue 16's range checks)
    pub(crate) const LOW_POWER_3: u64 = 400; // measured 327.02 (was 269.00 before issue 16's range checks)
    pub(crate) const LADRC_1: u64 = 120; // measured 95.62 (was 95.62 before issue 16's range checks)
    pub(crate) const LADRC_3: u64 = 380; // measured 312.02 (was 312.02 before issue 16's range checks)
    pub(crate) const LOOP_1: u64 = 220; // measured 177.52 (was 118.54 before issue 16's range checks)
    pub(crate) const LOOP_3: u64 = 710; // measured 590.78 (was 400.78 before issue 16's range checks)
    pub(crate) const SATURATION_3: u64 = 50; // measured 38.82 (was 38.82 before issue 16's range checks)
    pub(crate) const LAW_3: u64 = 150; // measured 123.00 (was 123.02 before issue 16's range checks)
    pub(crate) const SAT_PID_3: u64 = 630; // measured 498.44 (was 523.44 before issue 16's range checks)
    pub(crate) const PID_CRATE_3: u64 = 470; // measured 385.02 (was 385.02 before issue 16's range checks)
    pub(crate) const TICK6: u64 = 1_490; // measured 1237.44 (was 857.44 before issue 16's range checks)
    pub(crate) const TICK6_F64: u64 = 23_660; // measured 19712.28 (was 17649.28 before issue 16's range checks)
    pub(crate) const RIGID_BODY: u64 = 5_190; // measured 4318.60 (was 3017.20 before issue 16's range checks)
    pub(crate) const MECHANISM: u64 = 1_220; // measured 1010.14 (was 936.08 before issue 16's range checks)
}

/// Committed budgets for the Cortex-M0 (every float operation a soft-float call).
#[cfg(cortex_m0)]
mod budget {
    pub(crate) const CORE: &str = "Cortex-M0 (QEMU microbit), soft float";
    pub(crate) const STAGE_1: u64 = 890; // measured 738.56 (was 728.56 before issue 16's range checks)
    pub(crate) const STAGE_3: u64 = 2_700; // measured 2248.65 (was 2234.65 before issue 16's range checks)
    pub(crate) const CASCADED_1: u64 = 1_950; // measured 1620.25 (was 1507.28 before issue 16's range checks)
    pub(crate) const CASCADED_3: u64 = 5_920; // measured 4926.31 (was 4560.34 before issue 16's range checks)
    pub(crate) const CASCADED_F64_3: u64 = 12_830; // measured 10690.06 (was 10265.31 before issue 16's range checks)
    pub(crate) const STANDARD_1: u64 = 2_440; // measured 2030.53 (was 1926.53 before issue 16's range checks)
    pub(crate) const STANDARD_3: u64 = 7_380; // measured 6145.93 (was 5875.31 before issue 16's range checks)
    pub(crate) const FILTERED_1: u64 = 2_930; // measured 2435.15 (was 2341.12 before issue 16's range checks)
    pub(crate) const FILTERED_3: u64 = 8_990; // measured 7490.56 (was 7221.59 before issue 16's range checks)
    pub(crate) const LOW_POWER_1: u64 = 3_020; // measured 2509.25 (was 2418.28 before issue 16's range checks)
    pub(crate) const LOW_POWER_3: u64 = 9_050; // measured 7538.93 (was 7294.21 before issue 16's range checks)
    pub(crate) const LADRC_1: u64 = 3_320; // measured 2762.68 (was 2762.68 before issue 16's range checks)
    pub(crate) const LADRC_3: u64 = 10_040; // measured 8359.84 (was 8359.84 before issue 16's range checks)
    pub(crate) const LOOP_1: u64 = 4_430; // measured 3686.71 (was 3247.46 before issue 16's range checks)
    pub(crate) const LOOP_3: u64 = 11_450; // measured 9533.59 (was 8359.56 before issue 16's range checks)
    pub(crate) const SATURATION_3: u64 = 1_150; // measured 954.00 (was 954.00 before issue 16's range checks)
    pub(crate) const LAW_3: u64 = 4_170; // measured 3467.34 (was 3467.37 before issue 16's range checks)
    pub(crate) const SAT_PID_3: u64 = 8_820; // measured 7345.59 (was 6881.59 before issue 16's range checks)
    pub(crate) const PID_CRATE_3: u64 = 6_520; // measured 5427.21 (was 5427.21 before issue 16's range checks)
    pub(crate) const TICK6: u64 = 25_760; // measured 21463.25 (was 19115.25 before issue 16's range checks)
    pub(crate) const TICK6_F64: u64 = 55_260; // measured 46044.56 (was 42594.50 before issue 16's range checks)
    pub(crate) const RIGID_BODY: u64 = 220_750; // measured 183954.50 (was 136881.25 before issue 16's range checks)
    pub(crate) const MECHANISM: u64 = 27_930; // measured 23271.62 (was 19796.59 before issue 16's range checks)
}

#[entry]
fn main() -> ! {
    let Some(mut p) = cortex_m::Peripherals::take() else {
        hprintln!("peripherals taken twice");
        debug::exit(debug::EXIT_FAILURE);
        loop {
            cortex_m::asm::bkpt();
        }
    };
    start_counter(&mut p);
    let per_count = calibrate();
    let unit = if cfg!(feature = "dwt") {
        "cycles"
    } else {
        "instructions"
    };
    hprintln!("# {}", budget::CORE);
    hprintln!(
        "counter: {} {} per {} counts ({} iterations per row)",
        per_count.0,
        unit,
        per_count.1,
        ITERATIONS
    );
    let mut m = Meter {
        per_count,
        baseline: 0,
        failed: 0,
        tick6_f32: 0,
        cascaded_f32_3: 0,
    };
    m.baseline = c::baseline_f32_3(SEED, ITERATIONS, now);
    hprintln!(
        "baseline (loop + empty step): {} counts subtracted",
        m.baseline
    );
    hprintln!(
        "| {:<26} | {:>11} | {:>8} | {:<4} |",
        "hot path",
        unit,
        "budget",
        ""
    );
    hprintln!("|{:-<28}|{:->13}|{:->10}|{:-<6}|", "", "", "", "");

    use budget::*;
    m.row("stage f32 x1", STAGE_1, c::stage_f32_1);
    m.row("stage f32 x3", STAGE_3, c::stage_f32_3);
    let c1 = m.row("cascaded EHGO f32 x1", CASCADED_1, c::cascaded_f32_1);
    m.cascaded_f32_3 = m.row("cascaded EHGO f32 x3", CASCADED_3, c::cascaded_f32_3);
    m.row("cascaded EHGO f64 x3", CASCADED_F64_3, c::cascaded_f64_3);
    m.row("standard EHGO f32 x1", STANDARD_1, c::standard_f32_1);
    m.row("standard EHGO f32 x3", STANDARD_3, c::standard_f32_3);
    m.row("filtered cascaded f32 x1", FILTERED_1, c::filtered_f32_1);
    m.row("filtered cascaded f32 x3", FILTERED_3, c::filtered_f32_3);
    m.row("low-power EHGO f32 x1", LOW_POWER_1, c::low_power_f32_1);
    m.row("low-power EHGO f32 x3", LOW_POWER_3, c::low_power_f32_3);
    m.row("ladrc-no-std f32 x1", LADRC_1, c::ladrc_f32_1);
    m.row("ladrc-no-std f32 x3", LADRC_3, c::ladrc_f32_3);
    m.row("cascaded loop f32 x1", LOOP_1, c::cascaded_loop_f32_1);
    m.row("cascaded loop f32 x3", LOOP_3, c::cascaded_loop_f32_3);
    m.row("smooth sat f32 x3", SATURATION_3, c::saturation_f32_3);
    m.row("saturated law f32 x3", LAW_3, c::saturated_law_f32_3);
    m.row(
        "sat-control PID f32 x3",
        SAT_PID_3,
        c::sat_control_pid_f32_3,
    );
    m.row("pid crate f32 x3", PID_CRATE_3, c::pid_crate_f32_3);
    m.tick6_f32 = m.row("6-channel tick f32", TICK6, c::tick6_f32);
    m.row("6-channel tick f64", TICK6_F64, c::tick6_f64);
    m.row(
        "rigid-body RK4 step f32",
        RIGID_BODY,
        c::rigid_body_step_f32,
    );
    m.row("mechanism step f32", MECHANISM, c::mechanism_step_f32);

    // The issue's aims, reported (the budgets above are the gate).
    let aim = |what: &str, got: u64, limit: u64| {
        hprintln!(
            "aim {}: {}.{:02} <= {}: {}",
            what,
            got / 1000,
            (got % 1000) / 10,
            limit,
            if got <= limit * 1000 { "met" } else { "missed" }
        );
    };
    aim("6-channel tick f32", m.tick6_f32, AIM_TICK6);
    aim(
        "cascaded EHGO f32, per channel (x1)",
        c1,
        AIM_CASCADED_PER_CHANNEL,
    );
    aim(
        "cascaded EHGO f32, per channel (x3 / 3)",
        m.cascaded_f32_3 / 3,
        AIM_CASCADED_PER_CHANNEL,
    );

    if m.failed == 0 {
        hprintln!("all within budget");
        debug::exit(debug::EXIT_SUCCESS);
    } else {
        hprintln!("{} over budget", m.failed);
        debug::exit(debug::EXIT_FAILURE);
    }
    loop {
        cortex_m::asm::bkpt();
    }
}
