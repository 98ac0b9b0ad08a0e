//! The 2D line tension: its chain on a lattice disc, the forces' balance and virial, the
//! surface viscosity's indifference to rigid motion, the reordering hook, bad input.

use sph_core::glam::DVec2;
use sph_core::{Csr, D2, Par, Periodicity, lattice};
use sph_kernels::WendlandC4;
use sph_surface_tension::{Calibration, LineTension, SurfaceContext, SurfaceTension, SurfaceTensionError};

type S = D2<f64>;

const D: f64 = 1e-3;
const RE: f64 = 2.3e-3;
const RHO: f64 = 1000.0;
const SIGMA: f64 = 0.07;

/// A lattice disc of radius `r_over_d` spacings about the origin.
fn disc(r_over_d: usize) -> Vec<DVec2> {
    let m = r_over_d + 1;
    lattice::cell_centred_lattice::<S>(DVec2::splat(-(m as f64) * D), [2 * m, 2 * m, 1], D)
        .into_iter()
        .filter(|x| x.length() < r_over_d as f64 * D)
        .collect()
}

/// The fluid-fluid lists within the cut-off, self included.
fn lists(pos: &[DVec2]) -> Csr {
    let n = pos.len();
    let l: Vec<Vec<u32>> = (0..n)
        .map(|i| (0..n as u32).filter(|&j| (pos[j as usize] - pos[i]).length() < RE).collect())
        .collect();
    Csr::from_lists(&l)
}

fn calibrated(m: LineTension) -> LineTension {
    let mut m = m;
    SurfaceTension::<S>::calibrate(&mut m, &Calibration::new::<S>(D, RE, RHO).unwrap()).unwrap();
    m
}

struct Eval {
    acc: Vec<DVec2>,
    virial: Vec<f64>,
    energy: f64,
}

/// The model's accelerations (velocities `vel` if any), virial pressures and energy at `pos`.
fn evaluate(m: &mut LineTension, pos: &[DVec2], vel: Option<&[DVec2]>) -> Eval {
    let n = pos.len();
    let csr = lists(pos);
    let (mass, density) = (vec![RHO * D * D; n], vec![RHO; n]);
    let periodic = Periodicity::<S>::none();
    let kernel = WendlandC4::<S>::new(RE / 2.0).unwrap();
    let mut ctx = SurfaceContext::new(pos, &mass, &density, &csr, &[], &periodic, Par::Seq);
    if let Some(v) = vel {
        ctx = ctx.with_velocities(v);
    }
    let mut acc = vec![DVec2::ZERO; n];
    let mut virial = vec![0.0; n];
    // The measures first: they must not change what the force evaluation finds.
    assert!(m.virial_pressure_into(&kernel, &ctx, &mut virial));
    let energy = m.potential_energy(&kernel, &ctx).unwrap();
    m.accelerate(&kernel, &ctx, &mut acc);
    Eval { acc, virial, energy }
}

#[test]
fn the_chain_of_a_disc_is_one_closed_ring_under_tension_sigma() {
    let pos = disc(10);
    let mut m = calibrated(LineTension::new(SIGMA).unwrap());
    let e = evaluate(&mut m, &pos, None);
    let edges = m.edges().to_vec();
    // Every chain particle has two edges (a closed ring), on the outer row (within 1.5 d of
    // the rim), and no edge is longer than the cut-off.
    let mut degree = vec![0usize; pos.len()];
    for &(i, j) in &edges {
        degree[i] += 1;
        degree[j] += 1;
        assert!((pos[i] - pos[j]).length() < RE);
    }
    let on_chain: Vec<usize> = (0..pos.len()).filter(|&k| degree[k] > 0).collect();
    assert!(on_chain.iter().all(|&k| degree[k] == 2), "an open chain: {degree:?}");
    assert!(on_chain.iter().all(|&k| pos[k].length() > 8.5 * D));
    assert_eq!(on_chain.len(), edges.len());
    // Walking the ring from one particle visits every chain particle once.
    let mut next = vec![Vec::new(); pos.len()];
    for &(i, j) in &edges {
        next[i].push(j);
        next[j].push(i);
    }
    let (start, mut prev, mut at, mut visited) = (on_chain[0], on_chain[0], next[on_chain[0]][0], 1);
    while at != start {
        let step = if next[at][0] == prev { next[at][1] } else { next[at][0] };
        (prev, at, visited) = (at, step, visited + 1);
        assert!(visited <= on_chain.len());
    }
    assert_eq!(visited, on_chain.len());
    // Linear momentum: the forces cancel to round-off.
    let total: DVec2 = e.acc.iter().sum();
    let peak = e.acc.iter().map(|a| a.length()).fold(0.0, f64::max);
    assert!(total.length() < 1e-12 * peak, "|sum a| = {} against {peak}", total.length());
    // The forces' virial is the tension times the chain's length, sum_k x_k . F_k = -sigma L
    // (for any closed chain: each edge pulls its two ends together with sigma), so a drop's
    // interior carries sigma L / (2 A), sigma / R for a circle.
    let m_i = RHO * D * D;
    let length: f64 = edges.iter().map(|&(i, j)| (pos[i] - pos[j]).length()).sum();
    let work: f64 = (0..pos.len()).map(|k| pos[k].dot(e.acc[k]) * m_i).sum();
    assert!((work + SIGMA * length).abs() < 1e-12 * SIGMA * length, "{work} against {}", -SIGMA * length);
    // Only chain particles feel the tension.
    assert!((0..pos.len()).filter(|&k| degree[k] == 0).all(|k| e.acc[k] == DVec2::ZERO));
    // Energy sigma L and the virial pressure, sum_i V_i p_i = -sigma L / 2 in 2D, of the same
    // chain (measured before the force evaluation, so they read the chain it then found).
    assert!((e.energy - SIGMA * length).abs() < 1e-15);
    let virial: f64 = e.virial.iter().map(|p| p * D * D).sum();
    assert!((virial + 0.5 * SIGMA * length).abs() < 1e-12 * SIGMA * length);
    // The perimeter of a ring of radius R (the chain particles' mean distance) within 10 %.
    let radius = on_chain.iter().map(|&k| pos[k].length()).sum::<f64>() / on_chain.len() as f64;
    let ratio = length / (2.0 * core::f64::consts::PI * radius);
    assert!((1.0..1.1).contains(&ratio), "chain length over 2 pi R: {ratio}");
}

#[test]
fn the_surface_viscosity_leaves_a_translation_alone_and_damps_the_chain() {
    let pos = disc(8);
    let mut plain = calibrated(LineTension::new(SIGMA).unwrap());
    let at_rest = evaluate(&mut plain, &pos, None).acc;
    // A uniform velocity: no damping force at all.
    let mut damped = calibrated(LineTension::new(SIGMA).unwrap());
    let moving = evaluate(&mut damped, &pos, Some(&vec![DVec2::new(0.3, -0.2); pos.len()])).acc;
    for (a, b) in at_rest.iter().zip(&moving) {
        assert!((*a - *b).length() < 1e-9 * a.length().max(1.0), "{a} against {b}");
    }
    // A radial breathing velocity v = x / T: the chain's particles are damped against it
    // (the stretching edges resist), and the force still sums to zero.
    let vel: Vec<DVec2> = pos.iter().map(|x| *x * 10.0).collect();
    let mut m = calibrated(LineTension::new(SIGMA).unwrap());
    let acc = evaluate(&mut m, &pos, Some(&vel)).acc;
    let power: f64 = acc.iter().zip(&at_rest).zip(&vel).map(|((a, a0), v)| (*a - *a0).dot(*v)).sum();
    assert!(power < 0.0, "the damping does work {power} >= 0");
    let total: DVec2 = acc.iter().sum();
    assert!(total.length() < 1e-9 * acc.iter().map(|a| a.length()).fold(0.0, f64::max));
    // Switched off, it adds nothing.
    let mut off = calibrated(LineTension::new(SIGMA).unwrap().with_damping(0.0).unwrap());
    assert_eq!(evaluate(&mut off, &pos, Some(&vel)).acc, at_rest);
}

#[test]
fn permute_carries_the_chain_to_the_new_order_and_drops_removed_particles() {
    let pos = disc(6);
    let n = pos.len();
    let mut m = calibrated(LineTension::new(SIGMA).unwrap());
    evaluate(&mut m, &pos, None);
    let before = m.edges().to_vec();
    assert!(!before.is_empty());
    // Reverse the order: the particle now at k was at n - 1 - k.
    let perm: Vec<u32> = (0..n as u32).rev().collect();
    let mut reordered = m.clone();
    reordered.permute(&perm, n);
    let want: Vec<(usize, usize)> = before.iter().map(|&(i, j)| (n - 1 - i, n - 1 - j)).collect();
    assert_eq!(reordered.edges(), &want[..]);
    // The forces at the reordered positions are the old ones reordered.
    let pos_new: Vec<DVec2> = perm.iter().map(|&p| pos[p as usize]).collect();
    let (mut a, mut b) = (m.clone(), reordered);
    let old = evaluate(&mut a, &pos, None).acc;
    let new = evaluate(&mut b, &pos_new, None).acc;
    for (k, &p) in perm.iter().enumerate() {
        assert!((new[k] - old[p as usize]).length() < 1e-12 * old[p as usize].length().max(1e-3));
    }
    // Removing the first chain particle (kept first, the removed one last): its two edges
    // go, the rest follow the shift.
    let gone = before[0].0;
    let perm: Vec<u32> = (0..n as u32).filter(|&k| k as usize != gone).chain([gone as u32]).collect();
    let mut removed = m.clone();
    removed.permute(&perm, n - 1);
    let shift = |k: usize| if k > gone { k - 1 } else { k };
    let want: Vec<(usize, usize)> =
        before.iter().filter(|&&(i, j)| i != gone && j != gone).map(|&(i, j)| (shift(i), shift(j))).collect();
    assert_eq!(removed.edges(), &want[..]);
    assert_eq!(removed.edges().len(), before.len() - 2);
}

#[test]
fn bad_ratios_and_sigma_are_refused_with_the_value() {
    assert_eq!(LineTension::new(-1.0).unwrap_err(), SurfaceTensionError::InvalidSigma { sigma: -1.0 });
    let m = LineTension::new(1.0).unwrap();
    assert_eq!(
        m.clone().with_damping(-0.5).unwrap_err(),
        SurfaceTensionError::InvalidRatio { what: "surface viscosity ratio", value: -0.5 }
    );
    assert!(matches!(
        m.clone().with_line_friction(f64::INFINITY),
        Err(SurfaceTensionError::InvalidRatio { what: "line friction ratio", .. })
    ));
    assert_eq!(m.damping(), 3.0);
    assert_eq!(m.line_friction(), 6.0);
    // Limits: none before calibration; after it the capillary limit of physics.md §A.6 and
    // a finite pair-spring (hold and damping) limit.
    assert_eq!(SurfaceTension::<S>::limits(&m).capillary, f64::INFINITY);
    let l = SurfaceTension::<S>::limits(&calibrated(m));
    let h = RE / 2.0;
    let capillary = 0.25 * (RHO * h * h * h / (2.0 * core::f64::consts::PI)).sqrt();
    assert!((l.capillary / capillary - 1.0).abs() < 1e-12);
    let omega_d = (2.0 / (RHO * D * D * D)).sqrt();
    assert!(l.pair_spring.is_finite() && l.pair_spring <= 1.0 / (6.0 * omega_d) * (1.0 + 1e-12));
}
