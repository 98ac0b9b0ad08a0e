//! Integration tests of sph-core: particle storage, permutations, periodic displacements,
//! pass composition and `Par` determinism.

use proptest::prelude::*;
use sph_core::{
    Column, Csr, D2, D3, Needs, Par, ParticleError, ParticleInit, Particles, Pass, PassContext, PassError,
    Periodicity, PermuteScratch, Real, Space, Vector, for_each_space, lattice, real,
};

fn sample<S: Space>(n: usize) -> Particles<S> {
    let mut p = Particles::<S>::new();
    for k in 0..n {
        let x = real::<S>(k as f64);
        p.try_push(ParticleInit {
            pos: S::Vector::splat(x),
            vel: S::Vector::splat(-x),
            mass: x + S::Real::ONE,
            density: real::<S>(1000.0) + x,
        })
        .unwrap();
    }
    p
}

fn storage_round_trip<S: Space>() {
    let mut p = sample::<S>(5);
    assert_eq!(p.len(), 5);
    assert_eq!(p.column_bytes(Column::Pos).len(), 5 * S::DIM * size_of::<S::Real>());
    assert_eq!(p.column_bytes(Column::Mass).len(), 5 * size_of::<S::Real>());
    // Byte views alias the columns (no copy): the first mass reads back from its bytes.
    let bytes = p.column_bytes(Column::Mass);
    let first: S::Real = *sph_core_bytemuck_first(bytes);
    assert_eq!(first, S::Real::ONE);
    {
        let cols = p.split_mut();
        for (a, v) in cols.acc.iter_mut().zip(cols.vel.iter()) {
            *a = *v * real::<S>(2.0);
        }
        cols.pressure[4] = real::<S>(7.0);
    }
    assert_eq!(p.acc()[3], S::Vector::splat(real::<S>(-6.0)));
    assert_eq!(p.pressure()[4], real::<S>(7.0));
}
for_each_space!(storage_round_trip);

fn sph_core_bytemuck_first<T: bytemuck::Pod>(bytes: &[u8]) -> &T {
    &bytemuck::cast_slice::<u8, T>(bytes)[0]
}

fn permutation_moves_every_column<S: Space>() {
    let mut p = sample::<S>(4);
    let mut scratch = PermuteScratch::default();
    p.permute(&[2, 0, 3, 1], &mut scratch).unwrap();
    let expect = [2.0, 0.0, 3.0, 1.0];
    for (k, &e) in expect.iter().enumerate() {
        assert_eq!(p.pos()[k], S::Vector::splat(real::<S>(e)));
        assert_eq!(p.vel()[k], S::Vector::splat(real::<S>(-e)));
        assert_eq!(p.mass()[k], real::<S>(e + 1.0));
        assert_eq!(p.density()[k], real::<S>(1000.0 + e));
    }
    // Invalid permutations are rejected and leave the store as it was.
    let before = p.pos().to_vec();
    for bad in [&[0u32, 1, 2][..], &[0, 0, 1, 2], &[0, 1, 2, 9]] {
        assert!(matches!(p.permute(bad, &mut scratch), Err(ParticleError::InvalidPermutation { .. })));
    }
    assert_eq!(p.pos(), &before[..]);
}
for_each_space!(permutation_moves_every_column);

#[test]
fn bad_particles_are_rejected_with_their_value() {
    type S = D3<f64>;
    let mut p = Particles::<S>::new();
    let ok = ParticleInit::<S> { pos: glam::DVec3::ZERO, vel: glam::DVec3::ZERO, mass: 1.0, density: 1.0 };
    let cases = [
        (ParticleInit { pos: glam::DVec3::new(f64::NAN, 0.0, 0.0), ..ok }, "position"),
        (ParticleInit { vel: glam::DVec3::splat(f64::INFINITY), ..ok }, "velocity"),
        (ParticleInit { mass: -2.0, ..ok }, "mass -2"),
        (ParticleInit { density: 0.0, ..ok }, "density 0"),
    ];
    for (init, text) in cases {
        let err = p.try_push(init).unwrap_err();
        assert!(err.to_string().contains(text), "{err}");
    }
    assert!(p.is_empty());
    let err = p.try_extend_uniform(&[glam::DVec3::ZERO, glam::DVec3::ONE], 1.0, f64::NAN).unwrap_err();
    assert!(matches!(err, ParticleError::DensityNotPositive { index: 0, .. }));
    assert!(p.is_empty());
}

use sph_core::glam;

proptest! {
    /// Minimum-image displacements are the shortest over all images and odd in x_ij.
    #[test]
    fn minimum_image(a in prop::array::uniform3(-5.0f64..5.0), b in prop::array::uniform3(-5.0f64..5.0)) {
        let l = glam::DVec3::new(1.5, 2.0, 3.0);
        let per = Periodicity::<D3<f64>>::new(glam::DVec3::splat(-0.5), l, [true, true, false]).unwrap();
        let (xa, xb) = (glam::DVec3::from(a), glam::DVec3::from(b));
        let d = per.displacement(xa, xb);
        prop_assert!(d.x.abs() <= 0.75 + 1e-12 && d.y.abs() <= 1.0 + 1e-12);
        prop_assert!((d.z - (a[2] - b[2])).abs() < 1e-12);
        let back = per.displacement(xb, xa);
        // Odd except exactly at half a box, where both images are equally near.
        prop_assert!((d + back).length() < 1e-9 || (d.x.abs() - 0.75).abs() < 1e-9 || (d.y.abs() - 1.0).abs() < 1e-9);
        let w = per.wrap(xa);
        prop_assert!(w.x >= -0.5 && w.x < 1.0 && w.y >= -0.5 && w.y < 1.5);
        prop_assert!((per.displacement(w, xa)).length() < 1e-9);
    }
}

#[test]
fn periodic_box_is_validated() {
    let bad =
        Periodicity::<D2<f64>>::new(glam::DVec2::ZERO, glam::DVec2::new(0.0, 1.0), [true, false, false]);
    assert!(bad.unwrap_err().to_string().contains("length 0"));
    // Non-periodic axes are not checked.
    assert!(
        Periodicity::<D2<f64>>::new(glam::DVec2::ZERO, glam::DVec2::new(1.0, -1.0), [true, false, false])
            .is_ok()
    );
}

/// A pass that records its name into particle pressure, to observe order.
struct Mark(&'static str, f64, Needs, Needs);

impl<S: Space> Pass<S> for Mark {
    fn name(&self) -> &'static str {
        self.0
    }
    fn needs(&self) -> Needs {
        self.2
    }
    fn provides(&self) -> Needs {
        self.3
    }
    fn run(&mut self, ctx: &mut PassContext<'_, S>) -> Result<(), PassError> {
        let cols = ctx.particles.split_mut();
        for p in cols.pressure.iter_mut() {
            *p = *p * real::<S>(10.0) + real::<S>(self.1);
        }
        Ok(())
    }
}

#[test]
fn passes_compose_in_order_and_merge_needs() {
    type S = D2<f64>;
    let mut p = sample::<S>(3);
    let nbrs = Csr::new();
    let mut seq = (
        Mark("density", 1.0, Needs::NEIGHBORS, Needs::DENSITY),
        None::<Mark>,
        Some(Mark("shear", 2.0, Needs::DENSITY | Needs::NEIGHBORS, Needs::SHEAR_RATE)),
        Box::new(Mark("visc", 3.0, Needs::SHEAR_RATE | Needs::PRESSURE, Needs::NONE)) as Box<dyn Pass<S>>,
        (),
    );
    // DENSITY and SHEAR_RATE are provided inside the tuple; NEIGHBORS and PRESSURE are not.
    assert_eq!(Pass::<S>::needs(&seq), Needs::NEIGHBORS | Needs::PRESSURE);
    assert!(Pass::<S>::provides(&seq).contains(Needs::DENSITY | Needs::SHEAR_RATE));
    let mut ctx = PassContext::new(&mut p, &nbrs, 0.0, 1e-4, Par::Seq);
    seq.run(&mut ctx).unwrap();
    // Order 1, 2, 3 gives 123.
    assert!(p.pressure().iter().all(|&x| x == 123.0));
}

/// Par::Seq and Par::Rayon give identical gathers.
#[test]
fn par_modes_agree() {
    let pos = lattice::cell_centred_lattice::<D3<f64>>(glam::DVec3::ZERO, [20, 20, 20], 0.1);
    let f = |i: usize, out: &mut f64| *out = pos[i].length().sin() * (i as f64).sqrt();
    let mut a = vec![0.0; pos.len()];
    let mut b = vec![0.0; pos.len()];
    Par::Seq.for_each_mut(&mut a, f);
    Par::Rayon.for_each_mut(&mut b, f);
    assert_eq!(a, b);
    assert!(Par::Rayon.num_threads() >= 1);
    let (x, y) = Par::Rayon.join(|| 2 + 2, || 3 * 3);
    assert_eq!((x, y), (4, 9));
}

/// `Par::reduce` combines over a fixed tree: a floating-point sum (not associative) is the
/// same bitwise in both modes and equals the tree's own sum, which differs from the plain
/// left-to-right sum; the first match and the arg-max go to the lowest index; edge cases.
#[test]
fn reduce_is_deterministic_and_covers_every_index() {
    fn tree(x: &[f64]) -> f64 {
        if x.len() <= 64 { x.iter().sum() } else { tree(&x[..x.len() / 2]) + tree(&x[x.len() / 2..]) }
    }
    let x: Vec<f64> = (0..10_007).map(|i| ((i as f64) * 0.37).sin() * 10f64.powi(i % 13 - 6)).collect();
    let leaf = |r: core::ops::Range<usize>| x[r].iter().sum::<f64>();
    let add = |a: f64, b: f64| a + b;
    let seq = Par::Seq.reduce(x.len(), 64, &leaf, &add);
    let par = Par::Rayon.reduce(x.len(), 64, &leaf, &add);
    assert_eq!(seq.to_bits(), par.to_bits());
    // The tree by hand: halve at the midpoint until at most 64 items.
    assert_eq!(seq.to_bits(), tree(&x).to_bits());
    let plain: f64 = x.iter().sum();
    assert_ne!(seq.to_bits(), plain.to_bits(), "the data should tell the orders apart");
    assert!((seq - plain).abs() <= 1e-9 * x.iter().map(|v| v.abs()).sum::<f64>());
    // Every index exactly once.
    let count = Par::Rayon.reduce(x.len(), 7, &|r: core::ops::Range<usize>| r.len(), &|a, b| a + b);
    assert_eq!(count, x.len());
    // First match wins, whichever half finds one.
    let first = |r: core::ops::Range<usize>| r.into_iter().find(|&i| i % 1000 == 999 && i > 3000);
    assert_eq!(Par::Rayon.reduce(x.len(), 100, &first, &|a, b| a.or(b)), Some(3999));
    // Empty range: one leaf call on 0..0; a zero leaf length is clamped to one item.
    assert_eq!(Par::Rayon.reduce(0, 16, &|r: core::ops::Range<usize>| r.len(), &|a, b| a + b), 0);
    assert_eq!(Par::Seq.reduce(5, 0, &|r: core::ops::Range<usize>| r.len(), &|a, b| a.max(b)), 1);
}

#[test]
fn matrix_helpers() {
    use sph_core::Matrix;
    let a = glam::DVec3::new(1.0, 2.0, 3.0);
    let b = glam::DVec3::new(-1.0, 0.5, 4.0);
    let m = <glam::DMat3 as Matrix>::outer(a, b);
    for r in 0..3 {
        for c in 0..3 {
            assert_eq!(m.entry(r, c), a[r] * b[c]);
        }
    }
    assert_eq!(m * glam::DVec3::X, a * b.x);
    let id = <glam::DMat2 as Matrix>::IDENTITY;
    assert!((id.frobenius_norm() - 2f64.sqrt()).abs() < 1e-15);
}
