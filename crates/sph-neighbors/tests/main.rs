//! Integration tests of sph-neighbors: the cell grid against brute force (proptest), periodic
//! axes, cross-set queries, Verlet lists restricted after moves under half the skin,
//! determinism across `Par` modes, and errors.

use proptest::prelude::*;
use sph_core::{Csr, D2, D3, NeighborList, Par, Periodicity, Real, Space, Vector, lattice, real};
use sph_neighbors::{
    CellGrid, ChunkedList, NeighborError, brute_force_into, max_displacement, restrict_into,
};

fn to_vecs<S: Space>(pts: &[[f64; 3]]) -> Vec<S::Vector> {
    pts.iter().map(|c| S::Vector::from_components(c.map(real::<S>))).collect()
}

/// Grid query equals brute force, with both `Par` modes identical.
fn check<S: Space>(
    src: &[[f64; 3]],
    tgt: Option<&[[f64; 3]]>,
    radius: f64,
    periodic: Periodicity<S>,
) -> Result<(), TestCaseError> {
    let sources = to_vecs::<S>(src);
    let targets = tgt.map_or_else(|| sources.clone(), to_vecs::<S>);
    let r = real::<S>(radius);
    let mut grid = CellGrid::<S>::new(r, periodic).unwrap();
    grid.rebuild(&sources).unwrap();
    let (mut seq, mut par, mut brute) = (Csr::new(), Csr::new(), Csr::new());
    grid.query_into(&targets, Par::Seq, &mut seq).unwrap();
    grid.query_into(&targets, Par::Rayon, &mut par).unwrap();
    brute_force_into(&sources, &targets, r, &periodic, &mut brute).unwrap();
    prop_assert!(seq.check(sources.len()));
    prop_assert_eq!(&seq, &brute);
    prop_assert_eq!(&seq, &par);
    // The chunked form holds the same list.
    let (mut chunked, mut flat) = (ChunkedList::new(), Csr::new());
    grid.query_chunked_into(&targets, Par::Rayon, &mut chunked).unwrap();
    chunked.to_csr(&mut flat);
    prop_assert_eq!(&flat, &brute);
    prop_assert_eq!(chunked.num_targets(), targets.len());
    prop_assert_eq!(chunked.num_pairs(), brute.num_pairs());
    Ok(())
}

/// A Verlet list built at `radius + skin`, restricted after every particle of both sets moved
/// by `moves` (each scaled to under half the skin), equals brute force at `radius` for the
/// moved positions, on one thread and on two.
fn check_restrict<S: Space>(
    src: &[[f64; 3]],
    tgt: Option<&[[f64; 3]]>,
    moves: &[[f64; 3]],
    radius: f64,
    skin: f64,
    periodic: Periodicity<S>,
) -> Result<(), TestCaseError> {
    let sources = to_vecs::<S>(src);
    let targets = tgt.map_or_else(|| sources.clone(), to_vecs::<S>);
    let mut grid = CellGrid::<S>::new(real::<S>(radius + skin), periodic).unwrap();
    grid.rebuild(&sources).unwrap();
    let mut wide = ChunkedList::new();
    grid.query_chunked_into(&targets, Par::Seq, &mut wide).unwrap();
    // Each displacement at most 0.49 skin in length (components in [-1, 1] scaled by 0.28).
    let shift = |set: &[S::Vector], offset: usize| -> Vec<S::Vector> {
        set.iter()
            .enumerate()
            .map(|(i, &x)| {
                let m = moves[(i + offset) % moves.len()].map(|c| c * 0.28 * skin);
                periodic.wrap(x + to_vecs::<S>(&[m])[0])
            })
            .collect()
    };
    let moved_sources = shift(&sources, 0);
    let moved_targets = if tgt.is_some() { shift(&targets, 7) } else { moved_sources.clone() };
    prop_assert!(max_displacement::<S>(&moved_sources, &sources, &periodic).to_f64() < 0.5 * skin);
    let r = real::<S>(radius);
    let (mut seq, mut brute) = (Csr::new(), Csr::new());
    restrict_into::<S>(&wide, &moved_targets, &moved_sources, r, &periodic, Par::Seq, &mut seq).unwrap();
    brute_force_into(&moved_sources, &moved_targets, r, &periodic, &mut brute).unwrap();
    prop_assert_eq!(&seq, &brute);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let par = pool.install(|| {
        let mut par = Csr::new();
        restrict_into::<S>(&wide, &moved_targets, &moved_sources, r, &periodic, Par::Rayon, &mut par)
            .unwrap();
        par
    });
    prop_assert_eq!(&par, &brute);
    Ok(())
}

fn points(n: std::ops::Range<usize>, lo: f64, hi: f64) -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec(prop::array::uniform3(lo..hi), n)
}

fn periodic_box<S: Space>(flags: [bool; 3]) -> Periodicity<S> {
    let origin = S::Vector::splat(real::<S>(-1.0));
    let length = S::Vector::from_components([2.0, 2.0, 2.0].map(real::<S>));
    Periodicity::new(origin, length, flags).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn same_set_matches_brute_force(pts in points(0..600, -1.0, 1.0), radius in 0.05f64..0.6) {
        check::<D2<f64>>(&pts, None, radius, Periodicity::none())?;
        check::<D3<f64>>(&pts, None, radius, Periodicity::none())?;
        check::<D3<f32>>(&pts, None, radius, Periodicity::none())?;
    }

    #[test]
    fn cross_set_matches_brute_force(
        src in points(0..400, -1.0, 1.0),
        tgt in points(0..300, -1.5, 1.5),
        radius in 0.05f64..0.5,
    ) {
        check::<D2<f64>>(&src, Some(&tgt), radius, Periodicity::none())?;
        check::<D3<f64>>(&src, Some(&tgt), radius, Periodicity::none())?;
        check::<D2<f32>>(&src, Some(&tgt), radius, Periodicity::none())?;
    }

    #[test]
    fn periodic_matches_brute_force(
        pts in points(0..500, -1.0, 1.0),
        tgt in points(0..200, -1.4, 1.4),
        radius in 0.05f64..1.0,
        flags in prop::array::uniform3(any::<bool>()),
    ) {
        check::<D2<f64>>(&pts, None, radius, periodic_box::<D2<f64>>(flags))?;
        check::<D3<f64>>(&pts, None, radius, periodic_box::<D3<f64>>(flags))?;
        check::<D3<f64>>(&pts, Some(&tgt), radius, periodic_box::<D3<f64>>(flags))?;
    }

    /// The transpose of a cross-set list is the list of the swapped query, exactly (the
    /// simulation builds a wall's wall-to-fluid list this way).
    #[test]
    fn transpose_equals_the_swapped_query(
        src in points(0..400, -1.0, 1.0),
        tgt in points(0..300, -1.5, 1.5),
        radius in 0.05f64..0.5,
    ) {
        fn swapped<S: Space>(src: &[[f64; 3]], tgt: &[[f64; 3]], radius: f64) -> Result<(), TestCaseError> {
            let (a, b) = (to_vecs::<S>(src), to_vecs::<S>(tgt));
            let r = real::<S>(radius);
            let (mut ga, mut gb) = (CellGrid::<S>::new(r, Periodicity::none()).unwrap(), CellGrid::<S>::new(r, Periodicity::none()).unwrap());
            ga.rebuild(&a).unwrap();
            gb.rebuild(&b).unwrap();
            let (mut b_to_a, mut a_to_b, mut t) = (Csr::new(), Csr::new(), Csr::new());
            ga.query_into(&b, Par::Seq, &mut b_to_a).unwrap();
            gb.query_into(&a, Par::Seq, &mut a_to_b).unwrap();
            b_to_a.transpose_into(a.len(), &mut t);
            prop_assert!(t.check(b.len()));
            prop_assert_eq!(&t, &a_to_b);
            // The chunked list's transpose is the same list.
            let (mut chunked, mut chunked_t, mut flat) = (ChunkedList::new(), ChunkedList::new(), Csr::new());
            ga.query_chunked_into(&b, Par::Seq, &mut chunked).unwrap();
            chunked.transpose_into(a.len(), &mut chunked_t);
            chunked_t.to_csr(&mut flat);
            prop_assert_eq!(&flat, &a_to_b);
            prop_assert_eq!(chunked_t.num_targets(), a.len());
            Ok(())
        }
        swapped::<D2<f64>>(&src, &tgt, radius)?;
        swapped::<D3<f64>>(&src, &tgt, radius)?;
        swapped::<D3<f32>>(&src, &tgt, radius)?;
    }

    #[test]
    fn restricted_verlet_lists_match_brute_force(
        src in points(1..400, -1.0, 1.0),
        tgt in points(1..300, -1.4, 1.4),
        moves in points(1..50, -1.0, 1.0),
        radius in 0.05f64..0.45,
        skin_fraction in 0.0f64..0.5,
        flags in prop::array::uniform3(any::<bool>()),
    ) {
        let skin = skin_fraction * radius;
        check_restrict::<D2<f64>>(&src, None, &moves, radius, skin, Periodicity::none())?;
        check_restrict::<D3<f32>>(&src, Some(&tgt), &moves, radius, skin, Periodicity::none())?;
        check_restrict::<D3<f64>>(&src, None, &moves, radius, skin, periodic_box::<D3<f64>>(flags))?;
        check_restrict::<D2<f64>>(&src, Some(&tgt), &moves, radius, skin, periodic_box::<D2<f64>>(flags))?;
    }

    /// Sparse sets in a large domain stay correct (the grid widens its cells).
    #[test]
    fn sparse_far_apart(pts in points(1..50, -1e4, 1e4), radius in 0.5f64..2.0) {
        let mut pts = pts;
        pts.push([0.0, 0.0, 0.0]);
        pts.push([0.3, 0.0, 0.0]);
        check::<D3<f64>>(&pts, None, radius, Periodicity::none())?;
    }
}

/// A cubic lattice at h/d = 1.15 gives 57 neighbors per interior particle, 21 in 2D.
#[test]
fn lattice_neighbor_counts() {
    fn interior<S: Space>(expected: usize) {
        let d = real::<S>(1.0e-3);
        let n = 9;
        let pos = lattice::cell_centred_lattice::<S>(S::Vector::ZERO, [n; 3], d);
        let mut grid = CellGrid::<S>::new(real::<S>(2.3e-3), Periodicity::none()).unwrap();
        grid.rebuild(&pos).unwrap();
        let mut list = Csr::new();
        grid.query_into(&pos, Par::Rayon, &mut list).unwrap();
        let centre = if S::DIM == 3 { 4 + n * (4 + n * 4) } else { 4 + n * 4 };
        assert_eq!(list.neighbors(centre).len(), expected, "{}", S::NAME);
    }
    interior::<D2<f64>>(21);
    interior::<D3<f64>>(57);
    interior::<D3<f32>>(57);
}

/// Fully periodic lattice: every particle has the bulk count, including across the seams.
#[test]
fn periodic_lattice_has_no_surface() {
    type S = D3<f64>;
    let d = 1.0;
    let n = 6;
    let pos = lattice::cell_centred_lattice::<S>(sph_core::glam::DVec3::ZERO, [n; 3], d);
    let box_len = sph_core::glam::DVec3::splat(n as f64 * d);
    let periodic = Periodicity::<S>::new(sph_core::glam::DVec3::ZERO, box_len, [true; 3]).unwrap();
    let mut grid = CellGrid::new(2.3 * d, periodic).unwrap();
    grid.rebuild(&pos).unwrap();
    let mut list = Csr::new();
    grid.query_into(&pos, Par::Seq, &mut list).unwrap();
    assert!((0..pos.len()).all(|i| list.neighbors(i).len() == 57));
    assert_eq!(list.num_pairs(), 57 * pos.len());
}

/// The cell order is a permutation that groups particles by cell.
#[test]
fn cell_order_is_a_permutation() {
    type S = D2<f64>;
    let pos: Vec<_> = (0..1000)
        .map(|k| {
            let t = k as f64 * 0.618_033_988_75;
            sph_core::glam::DVec2::new((t * 7.3).fract() * 10.0, (t * 3.1).fract() * 10.0)
        })
        .collect();
    let mut grid = CellGrid::<S>::new(1.0, Periodicity::none()).unwrap();
    grid.rebuild(&pos).unwrap();
    let perm = grid.cell_order().to_vec();
    let mut seen = Vec::new();
    sph_core::check_permutation(&perm, pos.len(), &mut seen).unwrap();
    // Re-binning the permuted set gives the identity order.
    let permuted: Vec<_> = perm.iter().map(|&p| pos[p as usize]).collect();
    grid.rebuild(&permuted).unwrap();
    assert!(grid.cell_order().iter().enumerate().all(|(k, &p)| p as usize == k));
}

#[test]
fn errors_are_typed() {
    type S = D2<f64>;
    for r in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            CellGrid::<S>::new(r, Periodicity::none()),
            Err(NeighborError::RadiusNotPositive { .. })
        ));
    }
    let small = Periodicity::<S>::new(
        sph_core::glam::DVec2::ZERO,
        sph_core::glam::DVec2::new(1.0, 1.0),
        [true, false, false],
    )
    .unwrap();
    assert!(matches!(
        CellGrid::<S>::new(0.6, small),
        Err(NeighborError::PeriodicBoxTooSmall { axis: 0, .. })
    ));
    let mut grid = CellGrid::<S>::new(0.1, Periodicity::none()).unwrap();
    let bad = [sph_core::glam::DVec2::ZERO, sph_core::glam::DVec2::new(f64::NAN, 0.0)];
    assert_eq!(grid.rebuild(&bad), Err(NeighborError::NonFinitePosition { set: "source", index: 1 }));
    let good = [sph_core::glam::DVec2::ZERO];
    grid.rebuild(&good).unwrap();
    let mut list = Csr::new();
    // A failed rebuild is reported and a good one recovers.
    grid.query_into(&good, Par::Seq, &mut list).unwrap();
    assert_eq!(list.neighbors(0), &[0]);
    assert!(matches!(
        grid.query_into(&bad, Par::Seq, &mut list),
        Err(NeighborError::NonFinitePosition { set: "target", index: 1 })
    ));
    let _ = <S as Space>::Real::ONE;
}

/// Sets larger than one parallel chunk (1024 targets) give the brute-force lists, periodic too.
#[test]
fn multi_chunk_sets_match_brute_force() {
    let mut state: u64 = 12345;
    let mut next = || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let pts: Vec<[f64; 3]> = (0..5000).map(|_| [next(), next(), next()]).collect();
    let tgt: Vec<[f64; 3]> = (0..3000).map(|_| [1.3 * next(), 1.3 * next(), 1.3 * next()]).collect();
    check::<D3<f64>>(&pts, None, 0.12, Periodicity::none()).unwrap();
    check::<D3<f64>>(&pts, Some(&tgt), 0.12, periodic_box::<D3<f64>>([true, false, true])).unwrap();
    check::<D2<f32>>(&pts, None, 0.05, periodic_box::<D2<f32>>([true, true, false])).unwrap();
}

/// Many chunks of targets (the parallel restriction's split of the output between threads):
/// 20,000 jittered lattice points, moved under half the skin, against a fresh query.
#[test]
fn restriction_of_a_large_set_equals_a_fresh_query() {
    type S = D3<f32>;
    let d = 0.1f32;
    let mut pos = lattice::cell_centred_lattice::<S>(<S as Space>::Vector::ZERO, [40, 25, 20], d);
    let (radius, skin) = (0.26f32, 0.026f32);
    let mut seed = 7u64;
    let mut jitter = |scale: f32| {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        ((seed >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * scale
    };
    for x in &mut pos {
        *x += sph_core::glam::Vec3::new(jitter(0.2 * d), jitter(0.2 * d), jitter(0.2 * d));
    }
    let mut grid = CellGrid::<S>::new(radius + skin, Periodicity::none()).unwrap();
    grid.rebuild(&pos).unwrap();
    let mut wide = ChunkedList::new();
    grid.query_chunked_into(&pos, Par::Seq, &mut wide).unwrap();
    let moved: Vec<_> = pos
        .iter()
        .map(|&x| {
            x + sph_core::glam::Vec3::new(jitter(0.55 * skin), jitter(0.55 * skin), jitter(0.55 * skin))
        })
        .collect();
    assert!(max_displacement::<S>(&moved, &pos, &Periodicity::none()) < 0.5 * skin);
    let mut fresh = CellGrid::<S>::new(radius, Periodicity::none()).unwrap();
    fresh.rebuild(&moved).unwrap();
    let mut expected = Csr::new();
    fresh.query_into(&moved, Par::Seq, &mut expected).unwrap();
    // Some pairs left the support and some entered it (the test exercises both).
    let mut at_build = Csr::new();
    let mut build_grid = CellGrid::<S>::new(radius, Periodicity::none()).unwrap();
    build_grid.rebuild(&pos).unwrap();
    build_grid.query_into(&pos, Par::Seq, &mut at_build).unwrap();
    assert_ne!(at_build, expected);
    // On one thread, two (one split) and three (two levels of splits, four parts), each
    // twice into the same output, after a longer list was in it (nothing of it may leak).
    let none = Periodicity::none();
    let mut list = Csr::new();
    restrict_into::<S>(&wide, &moved, &moved, 2.0 * radius, &none, Par::Seq, &mut list).unwrap();
    assert!(list.num_pairs() > expected.num_pairs());
    for threads in [2, 1, 3, 2, 1, 3] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| restrict_into::<S>(&wide, &moved, &moved, radius, &none, Par::Rayon, &mut list))
            .unwrap();
        assert_eq!(list, expected, "{threads} threads");
        assert!(list.check(moved.len()), "{threads} threads");
        assert!((0..list.num_targets()).all(|i| list.neighbors(i) == expected.neighbors(i)));
    }
}

/// The restriction refuses a list of other sets and non-finite positions; the displacement is
/// infinite when it cannot be measured.
#[test]
fn restriction_errors_are_typed() {
    type S = D2<f64>;
    use sph_core::glam::DVec2;
    let pos = [DVec2::ZERO, DVec2::new(0.5, 0.0), DVec2::new(3.0, 0.0)];
    let mut grid = CellGrid::<S>::new(1.2, Periodicity::none()).unwrap();
    grid.rebuild(&pos).unwrap();
    let mut wide = ChunkedList::new();
    grid.query_chunked_into(&pos, Par::Seq, &mut wide).unwrap();
    let mut out = Csr::new();
    let none = Periodicity::none();
    assert_eq!(
        restrict_into::<S>(&wide, &pos[..2], &pos, 1.0, &none, Par::Seq, &mut out),
        Err(NeighborError::ListMismatch { targets: 2, listed: 3 })
    );
    assert_eq!(
        restrict_into::<S>(&wide, &pos, &pos[..1], 1.0, &none, Par::Seq, &mut out),
        Err(NeighborError::ListMismatch { targets: 1, listed: 3 })
    );
    let bad = [DVec2::ZERO, DVec2::new(f64::NAN, 0.0), DVec2::ZERO];
    assert_eq!(
        restrict_into::<S>(&wide, &bad, &pos, 1.0, &none, Par::Seq, &mut out),
        Err(NeighborError::NonFinitePosition { set: "target", index: 1 })
    );
    restrict_into::<S>(&wide, &pos, &pos, 1.0, &none, Par::Seq, &mut out).unwrap();
    assert_eq!(out, Csr::from_lists(&[vec![0, 1], vec![0, 1], vec![2]]));
    assert_eq!(max_displacement::<S>(&pos, &pos[..2], &none), f64::INFINITY);
    assert_eq!(max_displacement::<S>(&bad, &pos, &none), f64::INFINITY);
    let moved = [DVec2::new(0.3, 0.4), pos[1], pos[2]];
    assert!((max_displacement::<S>(&moved, &pos, &none) - 0.5).abs() < 1e-15);
    // Minimum image: a particle that crossed a periodic seam moved 0.1, not 1.9.
    let p = Periodicity::<S>::new(DVec2::ZERO, DVec2::new(2.0, 2.0), [true, false, false]).unwrap();
    let a = [DVec2::new(1.95, 0.0)];
    let b = [DVec2::new(0.05, 0.0)];
    assert!((max_displacement::<S>(&b, &a, &p) - 0.1).abs() < 1e-12);
}
