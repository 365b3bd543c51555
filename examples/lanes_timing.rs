//! The SIMD-lane measurement of `benches/lanes.rs` as the fastest of many alternating
//! rounds: on a shared host, whose bursts move criterion's medians by tens of percent, the
//! minimum of scalar and lanes timed in turn is the steadier comparison.
//!
//! ```text
//! cargo run --release --example lanes_timing                  # 300 rounds
//! cargo run --release --example lanes_timing -- --rounds 1000
//! ```
//!
//! Per lane type (`f64x2`, `f64x4`, `f32x4`, `f32x8`): the arm's period alone and the whole
//! SMC loop (benches/common/lanes.rs), the `L` runs one after the other against the lanes,
//! each checked equal bit for bit before anything is timed; nanoseconds per run-period.
#![allow(missing_docs)]

#[path = "../benches/common/mod.rs"]
mod common;
#[path = "../benches/common/lanes.rs"]
mod lanes;

use std::hint::black_box;
use std::time::Instant;

use lanes::{checked, Lanes, PERIODS};

/// The fastest of `rounds` timings of `a` and of `b`, taken in turn (s).
fn fastest<A, B>(rounds: usize, mut a: impl FnMut() -> A, mut b: impl FnMut() -> B) -> (f64, f64) {
    let (mut ta, mut tb) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..rounds {
        let t = Instant::now();
        black_box(a());
        ta = ta.min(t.elapsed().as_secs_f64());
        let t = Instant::now();
        black_box(b());
        tb = tb.min(t.elapsed().as_secs_f64());
    }
    (ta, tb)
}

fn row<V: Lanes>(name: &str, rounds: usize) {
    let (runs, loops) = checked::<V>(name);
    let per = |s: f64| s * 1e9 / (V::L * PERIODS) as f64;
    let (ps, pl) = fastest(rounds, || runs.scalar(), || runs.lanes());
    let (ls, ll) = fastest(rounds, || loops.scalar(), || loops.lanes());
    println!(
        "| {name} | {} | {:.1} / {:.1} | {:.2}× | {:.1} / {:.1} | {:.2}× |",
        V::L,
        per(ps),
        per(pl),
        ps / pl,
        per(ls),
        per(ll),
        ls / ll
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rounds = args
        .iter()
        .position(|a| a == "--rounds")
        .map(|i| args.get(i + 1).and_then(|v| v.parse().ok()).expect("--rounds takes a count"))
        .unwrap_or(300);
    println!(
        "| lanes | runs | arm period, scalar / lanes (ns per run-period) | ratio | SMC loop, scalar / lanes | ratio |"
    );
    println!("| --- | ---: | ---: | ---: | ---: | ---: |");
    row::<wide::f64x2>("f64x2", rounds);
    row::<wide::f64x4>("f64x4", rounds);
    row::<wide::f32x4>("f32x4", rounds);
    row::<wide::f32x8>("f32x8", rounds);
}
