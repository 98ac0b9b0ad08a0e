//! Neighbor lists from the cell grid against brute force.

use sph_sim::core::{Csr, D3, NeighborList, Par, Periodicity, glam::DVec3};
use sph_sim::neighbors::{CellGrid, brute_force_into};

use crate::{CaseResult, RunOptions};

const CASE: &str = "neighbor-search";

/// `resolution`: lattice points along each edge of the jittered 3D block (default 20, clamped
/// to 4..=40: the brute-force reference is O(N^2)).
pub(crate) fn brute_force(options: &RunOptions) -> Vec<CaseResult> {
    let n = options.resolution.unwrap_or(20).clamp(4, 40);
    let d = 1e-3;
    let mut pos = Vec::with_capacity(n * n * n);
    // Deterministic jitter of +-0.3 d (a fixed linear congruential sequence).
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut jitter = || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.6 * d
    };
    for c in 0..n {
        for b in 0..n {
            for a in 0..n {
                let base = DVec3::new(a as f64, b as f64, c as f64) * d;
                pos.push(base + DVec3::new(jitter(), jitter(), jitter()));
            }
        }
    }
    let radius = 2.3 * d;
    let periodic = Periodicity::none();
    let mut grid = CellGrid::<D3<f64>>::new(radius, periodic).expect("valid radius");
    grid.rebuild(&pos).expect("finite positions");
    let (mut seq, mut par, mut brute) = (Csr::new(), Csr::new(), Csr::new());
    grid.query_into(&pos, Par::Seq, &mut seq).expect("grid is current");
    grid.query_into(&pos, Par::Rayon, &mut par).expect("grid is current");
    brute_force_into(&pos, &pos, radius, &periodic, &mut brute).expect("finite positions");
    let mismatch =
        |a: &Csr, b: &Csr| (0..pos.len()).filter(|&i| a.neighbors(i) != b.neighbors(i)).count() as f64;
    let np = pos.len();
    vec![
        CaseResult::new(CASE, "targets_differing_from_brute_force", mismatch(&seq, &brute), 0.0)
            .with_particles(np),
        CaseResult::new(CASE, "targets_differing_seq_vs_rayon", mismatch(&seq, &par), 0.0).with_particles(np),
    ]
}
