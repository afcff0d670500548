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

/// The hot paths' aims (reported, not gated): the 6-channel tick within 300
/// instructions, the cascaded EHGO within 1.5× the hand-written one of `benches` (1500 ‰).
const AIM_TICK6: u64 = 300;
const AIM_RATIO_PER_MILLE: u64 = 1500;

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
/// (measured × 1.2, rounded up to 10; rustc 1.95, QEMU 7.2), with the measured count in each
/// comment (earlier counts: the root `CHANGELOG.md`). The mechanism step is the exception: its
/// count has risen to 1/1.07 of its budget (the physical perch's contact and grip).
#[cfg(not(cortex_m0))]
mod budget {
    pub(crate) const CORE: &str = "Cortex-M4F (QEMU mps2-an386), f32 on the FPU, f64 soft";
    pub(crate) const STAGE_1: u64 = 30; // measured 24.02
    pub(crate) const STAGE_3: u64 = 110; // measured 91.02
    pub(crate) const CASCADED_1: u64 = 90; // measured 79.02
    pub(crate) const CASCADED_3: u64 = 260; // measured 215.02
    pub(crate) const CASCADED_HOVER_1: u64 = 80; // measured 73.02
    pub(crate) const HAND_1: u64 = 30; // measured 20.02
    pub(crate) const HAND_3: u64 = 70; // measured 58.02
    pub(crate) const CASCADED_F64_3: u64 = 7_810; // measured 6508.88
    pub(crate) const STANDARD_1: u64 = 130; // measured 102.00
    pub(crate) const STANDARD_3: u64 = 330; // measured 272.00
    pub(crate) const HAND_STANDARD_1: u64 = 40; // measured 27.02
    pub(crate) const HAND_STANDARD_3: u64 = 100; // measured 83.02
    pub(crate) const FILTERED_1: u64 = 120; // measured 103.02
    pub(crate) const FILTERED_3: u64 = 340; // measured 292.00
    pub(crate) const LOW_POWER_1: u64 = 140; // measured 111.02
    pub(crate) const LOW_POWER_3: u64 = 360; // measured 309.02
    pub(crate) const LADRC_1: u64 = 120; // measured 95.62
    pub(crate) const LADRC_3: u64 = 380; // measured 312.04
    pub(crate) const LOOP_1: u64 = 220; // measured 169.52
    pub(crate) const LOOP_3: u64 = 600; // measured 458.08
    pub(crate) const SATURATION_3: u64 = 50; // measured 38.82
    pub(crate) const LAW_3: u64 = 140; // measured 110.00
    pub(crate) const SAT_PID_3: u64 = 440; // measured 359.12
    pub(crate) const PID_CRATE_3: u64 = 470; // measured 385.00
    pub(crate) const TICK6: u64 = 1_250; // measured 966.44
    pub(crate) const TICK6_F64: u64 = 28_610; // measured 23789.40
    pub(crate) const RIGID_BODY: u64 = 5_240; // measured 4350.58
    pub(crate) const MECHANISM: u64 = 980; // measured 918.68
}

/// Committed budgets for the Cortex-M0 (every float operation a soft-float call).
#[cfg(cortex_m0)]
mod budget {
    pub(crate) const CORE: &str = "Cortex-M0 (QEMU microbit), soft float";
    pub(crate) const STAGE_1: u64 = 1_340; // measured 1124.15
    pub(crate) const STAGE_3: u64 = 4_040; // measured 3360.68
    pub(crate) const CASCADED_1: u64 = 2_720; // measured 2260.25
    pub(crate) const CASCADED_3: u64 = 8_150; // measured 6781.96
    pub(crate) const CASCADED_HOVER_1: u64 = 2_400; // measured 1999.96
    pub(crate) const HAND_1: u64 = 1_410; // measured 1173.40
    pub(crate) const HAND_3: u64 = 4_220; // measured 3511.53
    pub(crate) const CASCADED_F64_3: u64 = 16_630; // measured 13864.31
    pub(crate) const STANDARD_1: u64 = 3_570; // measured 2968.53
    pub(crate) const STANDARD_3: u64 = 10_780; // measured 8987.31
    pub(crate) const HAND_STANDARD_1: u64 = 2_090; // measured 1738.03
    pub(crate) const HAND_STANDARD_3: u64 = 6_250; // measured 5204.56
    pub(crate) const FILTERED_1: u64 = 4_180; // measured 3491.43
    pub(crate) const FILTERED_3: u64 = 12_520; // measured 10448.09
    pub(crate) const LOW_POWER_1: u64 = 4_480; // measured 3731.28
    pub(crate) const LOW_POWER_3: u64 = 13_450; // measured 11226.15
    pub(crate) const LADRC_1: u64 = 3_320; // measured 2762.65
    pub(crate) const LADRC_3: u64 = 10_040; // measured 8359.81
    pub(crate) const LOOP_1: u64 = 5_120; // measured 4254.62
    pub(crate) const LOOP_3: u64 = 13_550; // measured 11251.43
    pub(crate) const SATURATION_3: u64 = 1_150; // measured 954.00
    pub(crate) const LAW_3: u64 = 4_150; // measured 3454.34
    pub(crate) const SAT_PID_3: u64 = 7_450; // measured 6219.03
    pub(crate) const PID_CRATE_3: u64 = 6_520; // measured 5427.21
    pub(crate) const TICK6: u64 = 29_950; // measured 24934.18
    pub(crate) const TICK6_F64: u64 = 62_610; // measured 52106.00
    pub(crate) const RIGID_BODY: u64 = 216_750; // measured 180631.50
    pub(crate) const MECHANISM: u64 = 24_990; // measured 20976.34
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
    m.row(
        "cascaded EHGO f32 x1 hover",
        CASCADED_HOVER_1,
        c::cascaded_hover_f32_1,
    );
    let hand1 = m.row(
        "hand-written cascaded f32 x1",
        HAND_1,
        c::hand_written_f32_1,
    );
    let hand3 = m.row(
        "hand-written cascaded f32 x3",
        HAND_3,
        c::hand_written_f32_3,
    );
    m.row("standard EHGO f32 x1", STANDARD_1, c::standard_f32_1);
    m.row("standard EHGO f32 x3", STANDARD_3, c::standard_f32_3);
    m.row(
        "hand-written standard f32 x1",
        HAND_STANDARD_1,
        c::hand_written_standard_f32_1,
    );
    m.row(
        "hand-written standard f32 x3",
        HAND_STANDARD_3,
        c::hand_written_standard_f32_3,
    );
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

    // The hot paths' aims, reported (the budgets above are the gate).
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
    // Same-run ratios to the hand-written cascaded EHGO, in thousandths.
    let ratio = |crate_count: u64, hand: u64| crate_count * 1000 / hand.max(1);
    aim(
        "cascaded EHGO / hand-written x1, per mille",
        ratio(c1, hand1) * 1000,
        AIM_RATIO_PER_MILLE,
    );
    aim(
        "cascaded EHGO / hand-written x3, per mille",
        ratio(m.cascaded_f32_3, hand3) * 1000,
        AIM_RATIO_PER_MILLE,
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
