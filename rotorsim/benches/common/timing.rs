//! Timing helper shared by the benches (included with `#[path]`: rotorsim/benches/hinf.rs,
//! rotorsim-lmi/benches/lmi.rs).

use std::time::Instant;

/// Runs `f` `repeats` times: the shortest wall-clock time in seconds (on a shared machine the
/// minimum is the run least disturbed by other work) and the last run's result.
pub fn best_of<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    assert!(repeats > 0, "best of zero runs");
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..repeats {
        let start = Instant::now();
        let r = f();
        best = best.min(start.elapsed().as_secs_f64());
        out = Some(r);
    }
    (best, out.expect("at least one run"))
}
