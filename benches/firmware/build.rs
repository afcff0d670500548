//! Picks the memory layout for the target: MPS2 AN386 (Cortex-M4F) for `thumbv7em`, the
//! micro:bit's nRF51 (Cortex-M0) for `thumbv6m`.
use std::{env, fs, path::PathBuf};

fn main() {
    let target = env::var("TARGET").unwrap_or_default();
    let layout = if target.starts_with("thumbv6m") {
        "memory/microbit.x"
    } else {
        "memory/mps2-an386.x"
    };
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    fs::copy(layout, out.join("memory.x")).expect("memory layout readable");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed={layout}");
    println!("cargo:rerun-if-changed=build.rs");
    // The budgets differ per core: `cortex_m0` selects the soft-float ones.
    println!("cargo::rustc-check-cfg=cfg(cortex_m0)");
    if target.starts_with("thumbv6m") {
        println!("cargo::rustc-cfg=cortex_m0");
    }
}
