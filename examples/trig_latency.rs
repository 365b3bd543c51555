//! Latency and throughput of the bounded-range trigonometry (`pm_model::trig`) against the
//! full-range functions (`std`, i.e. glibc's libm here), in `f32` and `f64`.
//!
//! ```text
//! cargo run --release --example trig_latency        # taskset -c 1 for steadier figures
//! ```
//!
//! Latency: each call's argument depends on the previous result (`x ← 0.5 + 0.4·s·c`, three
//! arithmetic operations included in the figure), as in the loop's RK4 stages. Throughput:
//! independent arguments. Median of 7 rounds of 10⁷ calls.
#![allow(missing_docs)]

use std::hint::black_box;
use std::time::Instant;

use pm_model::Real;

const CALLS: usize = 10_000_000;

fn median_ns(mut f: impl FnMut() -> f64) -> f64 {
    let mut rounds: Vec<f64> = (0..7)
        .map(|_| {
            let t0 = Instant::now();
            black_box(f());
            t0.elapsed().as_nanos() as f64 / CALLS as f64
        })
        .collect();
    rounds.sort_by(f64::total_cmp);
    rounds[3]
}

fn sin_cos_chain<T: Real>(fast: bool) -> f64 {
    let mut x = black_box(T::lit(0.3));
    let (a, b) = (T::lit(0.5), T::lit(0.4));
    for _ in 0..CALLS {
        let (s, c) = if fast { x.sin_cos_fast() } else { x.sin_cos() };
        x = a + b * s * c;
    }
    x.to_f64()
}

fn atan2_chain<T: Real>(fast: bool) -> f64 {
    let mut x = black_box(T::lit(0.3));
    let (a, b, d) = (T::lit(0.5), T::lit(0.4), T::lit(1.3));
    for _ in 0..CALLS {
        let t = if fast { x.atan2_fast(d) } else { x.atan2(d) };
        x = a + b * t;
    }
    x.to_f64()
}

fn sin_cos_throughput<T: Real>(fast: bool) -> f64 {
    let step = T::lit(1e-7);
    let mut acc = T::zero();
    let mut x = black_box(T::lit(-1.0));
    for _ in 0..CALLS {
        let (s, c) = if fast { x.sin_cos_fast() } else { x.sin_cos() };
        acc += s + c;
        x += step;
    }
    acc.to_f64()
}

fn row<T: Real>(name: &str) {
    let lat = (median_ns(|| sin_cos_chain::<T>(false)), median_ns(|| sin_cos_chain::<T>(true)));
    let thr = (median_ns(|| sin_cos_throughput::<T>(false)), median_ns(|| sin_cos_throughput::<T>(true)));
    let at = (median_ns(|| atan2_chain::<T>(false)), median_ns(|| atan2_chain::<T>(true)));
    println!("{name:<5} {:>10.2} {:>10.2} {:>10.2} {:>10.2} {:>10.2} {:>10.2}", lat.0, lat.1, thr.0, thr.1, at.0, at.1);
}

fn main() {
    println!("ns per call      sin_cos latency       sin_cos throughput        atan2 latency");
    println!("{:<5} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}", "", "std", "fast", "std", "fast", "std", "fast");
    row::<f64>("f64");
    row::<f32>("f32");
}
