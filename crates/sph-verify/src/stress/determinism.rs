//! Determinism (physics.md §C.10): thread counts, repeated runs, and the noise floor of a
//! perturbed run.

use sph_sim::core::{D2, Par, Periodicity};
use sph_sim::post::coincidence;

use crate::cases::flow::{failure, stamp};
use crate::cases::viscoplastic::{Ribbed, RibbedRun, ribbed_drop};
use crate::{CaseResult, RunOptions};

type Error = Box<dyn std::error::Error>;

/// Case name.
const CASE: &str = "determinism";
/// The perturbation of one particle's position, m.
const PERTURBATION: f64 = 1e-9;

/// Runs `spec` on a pool of `threads` threads.
fn on_threads(spec: Ribbed, threads: usize) -> Result<RibbedRun, Error> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    pool.install(|| ribbed_drop(spec).map_err(|e| e.to_string())).map_err(Into::into)
}

/// Fraction of `b`'s particles within h (1.15 d) of one of `a`'s: the Fig. 6 coincidence of
/// two whole fluids.
fn site_coincidence(a: &RibbedRun, b: &RibbedRun) -> Result<f64, Error> {
    let volume = vec![1.0; b.positions.len()];
    let c = coincidence::<D2<f64>>(
        &a.positions,
        a.positions.len() as f64,
        &b.positions,
        &volume,
        1.15 * a.spacing,
        &Periodicity::none(),
    )?;
    Ok(c.site)
}

/// The `determinism` stress case (physics.md §C.10): the Newtonian slag block of
/// `yield-stress-sweep` (`resolution` particles across, default 8) run on 2 threads, on 1
/// thread, sequentially, and on 2 threads again: all four final states are bitwise equal
/// (state hashes), and the Fig. 6-type coincidence of two identical runs (particles within h
/// of one another) is 100 %. A run with one particle moved by 1e-9 m gives the chaotic
/// divergence, reported as the noise floor for Fig. 6 comparisons: the RMS distance between
/// the two runs' particles, in d, with their coincidence in `measured` (no bound: a report).
pub(crate) fn determinism(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(8).clamp(4, 60);
    let base = Ribbed::new(n, 0.0);
    let runs = (|| -> Result<_, Error> {
        let two = on_threads(base, 2)?;
        let one = on_threads(base, 1)?;
        let seq = ribbed_drop(Ribbed { par: Par::Seq, ..base })?;
        let again = on_threads(base, 2)?;
        let perturbed = on_threads(Ribbed { perturb: PERTURBATION, ..base }, 2)?;
        Ok((two, one, seq, again, perturbed))
    })();
    let (two, one, seq, again, perturbed) = match runs {
        Ok(r) => r,
        Err(e) => return failure(CASE, "runs", &*e),
    };
    let differ = |a: &RibbedRun, b: &RibbedRun| f64::from(u8::from(a.hash != b.hash));
    let mut out = vec![
        CaseResult::new(CASE, "hash_differs_1_vs_2_threads", differ(&one, &two), 0.0),
        CaseResult::new(CASE, "hash_differs_sequential_vs_2_threads", differ(&seq, &two), 0.0),
        CaseResult::new(CASE, "hash_differs_run_to_run", differ(&again, &two), 0.0),
    ];
    match site_coincidence(&two, &again) {
        Ok(c) => out.push(CaseResult::compare(CASE, "coincidence_of_identical_runs", c, 1.0, 0.0)),
        Err(e) => out.extend(failure(CASE, "coincidence", &*e)),
    }
    let rms = if perturbed.positions.len() == two.positions.len() {
        let sum: f64 =
            two.positions.iter().zip(&perturbed.positions).map(|(a, b)| (*a - *b).length_squared()).sum();
        (sum / two.positions.len() as f64).sqrt() / two.spacing
    } else {
        f64::NAN
    };
    let mut r = CaseResult::new(CASE, "perturbed_1e-9m_rms_divergence_over_d", rms, f64::INFINITY);
    r.measured = site_coincidence(&two, &perturbed).ok();
    out.push(r);
    stamp(out, two.particles, two.steps * 5)
}
