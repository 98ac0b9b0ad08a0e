//! Surface-tension models: calibration constants, pair-force signs, limits, momentum.

use sph_boundary::Wetting;
use sph_core::{Csr, D2, D3, Par, Periodicity, Real, Space, Vector, lattice, real};
use sph_kernels::WendlandC4;
use sph_surface_tension::{
    Akinci, Calibration, FreeSurfaceTest, Kondo, NoSurfaceTension, SurfaceContext, SurfaceTension,
    SurfaceTensionError, WallContact, WallView, akinci_adhesion_shape, akinci_cohesion_shape,
    kondo_lattice_sum, kondo_shape,
};

const D: f64 = 1e-3;
const RE: f64 = 2.3e-3;

fn calibrated<S: Space, M: SurfaceTension<S>>(mut m: M, rho: f64) -> M {
    m.calibrate(&Calibration::new::<S>(D, RE, rho).unwrap()).unwrap();
    m
}

/// Accelerations of a particle set with all-pairs neighbor lists (and optional wall).
fn accelerations<S: Space, M: SurfaceTension<S>>(
    m: &mut M,
    pos: &[S::Vector],
    rho: f64,
    walls: &[WallView<'_, S>],
) -> Vec<S::Vector> {
    let n = pos.len();
    let all: Vec<Vec<u32>> = (0..n).map(|_| (0..n as u32).collect()).collect();
    let csr = Csr::from_lists(&all);
    let mass = vec![real::<S>(rho * D.powi(S::DIM as i32)); n];
    let density = vec![real::<S>(rho); n];
    let periodic = Periodicity::<S>::none();
    let kernel = WendlandC4::<S>::new(real::<S>(RE / 2.0)).unwrap();
    let ctx = SurfaceContext::new(pos, &mass, &density, &csr, walls, &periodic, Par::Seq);
    let mut acc = vec![S::Vector::ZERO; n];
    m.accelerate(&kernel, &ctx, &mut acc);
    acc
}

fn pair_x<S: Space>(r: f64) -> Vec<S::Vector> {
    vec![S::Vector::ZERO, S::Vector::from_components([real::<S>(r), real::<S>(0.0), real::<S>(0.0)])]
}

#[test]
fn kondo_lattice_sums_match_physics_md() {
    // physics.md §A.3: r_e = 2.3 d -> 2.2037 d^3 (3D), 1.0373 d^3 (2D); 3.1 d -> 26.458, 9.697.
    for (dim, re, want) in [(3, 2.3, 2.2037), (2, 2.3, 1.0373), (3, 3.1, 26.458), (2, 3.1, 9.697)] {
        let got = kondo_lattice_sum(dim, 1.0, re);
        assert!((got / want - 1.0).abs() < 1e-4, "dim {dim}, r_e {re} d: S_E = {got}, want {want}");
        // Scales as d^3.
        let scaled = kondo_lattice_sum(dim, 2e-3, re * 2e-3) / 8e-9;
        assert!((scaled / got - 1.0).abs() < 1e-12);
    }
}

#[test]
fn kondo_shape_derivative_is_the_pair_force_profile() {
    for k in 1..200 {
        let r = k as f64 * RE / 200.0;
        let h = 1e-9;
        let de = (kondo_shape(r + h, D, RE) - kondo_shape(r - h, D, RE)) / (2.0 * h);
        let want = if r < RE { (r - D) * (r - RE) } else { 0.0 };
        assert!((de - want).abs() < 1e-9 * RE * RE, "r = {r}: {de} vs {want}");
    }
    assert_eq!(kondo_shape(RE, D, RE), 0.0);
}

#[test]
fn paper_slag_coefficient_and_limits() {
    // physics.md §A.3 and §A.6: C = 453.8 N/m^2; pair force 1.8e-4 N at 1.5 d; capillary
    // limit 2.8e-4 s; pair-spring period 9.3e-3 s -> limit 9.3e-4 s.
    let st = calibrated::<D3<f64>, _>(Kondo::new(0.5).unwrap(), 2600.0);
    let c = st.coefficient().unwrap();
    assert!((c - 453.8).abs() < 0.1, "C = {c}");
    let f = st.pair_force(1.5 * D).abs();
    assert!((f - 1.8e-4).abs() < 0.05e-4, "|F(1.5 d)| = {f}");
    let l = SurfaceTension::<D3<f64>>::limits(&st);
    assert!((l.capillary - 2.8e-4).abs() < 0.05e-4, "capillary {}", l.capillary);
    assert!((l.pair_spring - 9.3e-4).abs() < 0.1e-4, "pair spring {}", l.pair_spring);
}

fn pair_signs<S: Space, M: SurfaceTension<S> + Clone>(model: M, name: &str) {
    let mut m = calibrated::<S, _>(model, 1000.0);
    // Particle 0 at the origin, particle 1 at +x r: attraction gives a_0.x > 0.
    for (r, sign) in [(1.5 * D, 1.0), (0.8 * D, -1.0), (2.0 * D, 1.0)] {
        let a = accelerations::<S, _>(&mut m, &pair_x::<S>(r), 1000.0, &[]);
        let ax = a[0].to_components()[0].to_f64();
        let ax1 = a[1].to_components()[0].to_f64();
        assert!(ax * sign > 0.0, "{name}: r = {r}: a_0.x = {ax} has the wrong sign");
        assert!((ax + ax1).abs() <= 1e-12 * ax.abs(), "{name}: pair force not antisymmetric");
    }
    for r in [RE, 1.01 * RE, 3.0 * RE] {
        let a = accelerations::<S, _>(&mut m, &pair_x::<S>(r), 1000.0, &[]);
        assert_eq!(a[0], S::Vector::ZERO, "{name}: force beyond the cut-off at {r}");
    }
}

#[test]
fn kondo_pair_attracts_at_1_5d_repels_at_0_8d_and_vanishes_at_d_and_beyond_2h() {
    pair_signs::<D2<f64>, _>(Kondo::new(1.0).unwrap(), "kondo 2D");
    pair_signs::<D3<f64>, _>(Kondo::new(1.0).unwrap(), "kondo 3D");
    for dim3 in [false, true] {
        let a = if dim3 {
            let mut m = calibrated::<D3<f64>, _>(Kondo::new(1.0).unwrap(), 1000.0);
            accelerations::<D3<f64>, _>(&mut m, &pair_x::<D3<f64>>(D), 1000.0, &[])[0].length()
        } else {
            let mut m = calibrated::<D2<f64>, _>(Kondo::new(1.0).unwrap(), 1000.0);
            accelerations::<D2<f64>, _>(&mut m, &pair_x::<D2<f64>>(D), 1000.0, &[])[0].length()
        };
        assert!(a < 1e-9, "force at r = d: {a}");
    }
}

#[test]
fn akinci_pair_forces_have_the_expected_signs() {
    // Cohesion spline: repulsive below q = 0.27, attractive above; adhesion attractive only.
    assert!(akinci_cohesion_shape(0.2) < 0.0 && akinci_cohesion_shape(0.4) > 0.0);
    assert!((akinci_cohesion_shape(0.5) - 1.0).abs() < 1e-12);
    assert_eq!(akinci_adhesion_shape(0.5), 0.0);
    assert!((akinci_adhesion_shape(0.75) - 0.5f64.sqrt()).abs() < 1e-12);
    // Two isolated particles: the normals are opposite, so the curvature term pushes them apart;
    // cohesion dominates at 1.5 d and beyond; no force past the cut-off.
    let mut m = calibrated::<D2<f64>, _>(Akinci::new(1.0).unwrap(), 1000.0);
    let a = accelerations::<D2<f64>, _>(&mut m, &pair_x::<D2<f64>>(3.0 * RE), 1000.0, &[]);
    assert_eq!(a[0], sph_core::glam::DVec2::ZERO);
    let a = accelerations::<D2<f64>, _>(&mut m, &pair_x::<D2<f64>>(1.5 * D), 1000.0, &[]);
    assert!((a[0] + a[1]).length() <= 1e-12 * a[0].length(), "not antisymmetric");
}

#[test]
fn wall_adhesion_scales_with_the_young_factor() {
    // One fluid particle 1.5 d above one wall particle.
    let fluid = vec![sph_core::glam::DVec2::new(0.0, 1.5 * D)];
    let wall = vec![sph_core::glam::DVec2::ZERO];
    let wall_list = Csr::from_lists(&[vec![0]]);
    let mut m = calibrated::<D2<f64>, _>(Kondo::new(1.0).unwrap(), 1000.0);
    let mut pull = |w: Wetting| {
        let views = [WallView { pos: &wall, neighbors: &wall_list, wetting: w }];
        accelerations::<D2<f64>, _>(&mut m, &fluid, 1000.0, &views)[0].y
    };
    let full = pull(Wetting::ContactAngle(0.0));
    assert!(full < 0.0, "a fully wetting wall attracts: {full}");
    for theta in [60.0f64, 90.0, 120.0, 160.0, 180.0] {
        let want = full * 0.5 * (1.0 + theta.to_radians().cos());
        let got = pull(Wetting::ContactAngle(theta));
        assert!((got - want).abs() <= 1e-12 * full.abs(), "theta {theta}: {got} vs {want}");
    }
    assert_eq!(pull(Wetting::Factor(0.0)), 0.0);
}

fn momentum_of_random_cloud<S: Space, M: SurfaceTension<S>>(model: M) -> f64 {
    // A jittered lattice block: total surface-tension force sums to round-off.
    let mut pos = lattice::cell_centred_lattice::<S>(S::Vector::ZERO, [8; 3], real::<S>(D));
    for (k, x) in pos.iter_mut().enumerate() {
        let c = x.to_components();
        let j = |s: usize| real::<S>(0.2 * D * ((k * 7919 + s * 104_729) % 1000) as f64 / 1000.0 - 0.1 * D);
        *x = S::Vector::from_components([c[0] + j(1), c[1] + j(2), c[2] + j(3)]);
    }
    let mut m = calibrated::<S, _>(model, 1000.0);
    let a = accelerations::<S, _>(&mut m, &pos, 1000.0, &[]);
    let total = a.iter().fold(S::Vector::ZERO, |s, &x| s + x);
    let scale: f64 = a.iter().map(|x| x.length().to_f64()).fold(0.0, f64::max);
    assert!(scale > 0.0);
    total.length().to_f64() / scale
}

#[test]
fn fluid_forces_conserve_linear_momentum() {
    for rel in [
        momentum_of_random_cloud::<D2<f64>, _>(Kondo::new(1.0).unwrap()),
        momentum_of_random_cloud::<D3<f64>, _>(Kondo::new(1.0).unwrap()),
        momentum_of_random_cloud::<D2<f64>, _>(Akinci::new(1.0).unwrap()),
        momentum_of_random_cloud::<D3<f64>, _>(Akinci::new(1.0).unwrap()),
    ] {
        assert!(rel < 1e-12, "|sum F| / max |F| = {rel}");
    }
}

#[test]
fn bad_input_is_refused_with_the_value() {
    assert_eq!(Kondo::new(-1.0), Err(SurfaceTensionError::InvalidSigma { sigma: -1.0 }));
    assert!(matches!(Akinci::new(f64::NAN), Err(SurfaceTensionError::InvalidSigma { .. })));
    assert_eq!(
        Calibration::new::<D2<f64>>(1e-3, 1e-3, 1000.0),
        Err(SurfaceTensionError::InvalidLengths { spacing: 1e-3, cutoff: 1e-3 })
    );
    assert_eq!(
        Calibration::new::<D2<f64>>(1e-3, 2e-3, 0.0),
        Err(SurfaceTensionError::InvalidDensity { density: 0.0 })
    );
    assert!(Wetting::ContactAngle(181.0).validate().is_err());
    assert!(Wetting::Factor(-0.1).validate().is_err());
    assert_eq!(SurfaceTension::<D2<f64>>::limits(&NoSurfaceTension).capillary, f64::INFINITY);
}

/// `U` of [`SurfaceTension::potential_energy`] for a fluid set with all-pairs lists and one
/// wall set (all pairs too), at uniform density `rho`.
fn potential<S: Space, M: SurfaceTension<S>>(
    m: &mut M,
    pos: &[S::Vector],
    wall: &[S::Vector],
    rho: f64,
) -> f64 {
    let n = pos.len();
    let all: Vec<Vec<u32>> = (0..n).map(|_| (0..n as u32).collect()).collect();
    let to_wall: Vec<Vec<u32>> = (0..n).map(|_| (0..wall.len() as u32).collect()).collect();
    let (csr, wall_csr) = (Csr::from_lists(&all), Csr::from_lists(&to_wall));
    let views = [WallView { pos: wall, neighbors: &wall_csr, wetting: Wetting::ContactAngle(60.0) }];
    let mass = vec![real::<S>(rho * D.powi(S::DIM as i32)); n];
    let density = vec![real::<S>(rho); n];
    let periodic = Periodicity::<S>::none();
    let kernel = WendlandC4::<S>::new(real::<S>(RE / 2.0)).unwrap();
    let ctx = SurfaceContext::new(pos, &mass, &density, &csr, &views, &periodic, Par::Seq);
    m.potential_energy(&kernel, &ctx).expect("the model provides a potential energy")
}

/// physics.md §B.10: each pair force is minus the gradient of the model's potential energy.
/// A jittered block above a wall row (fluid-fluid and fluid-wall pairs in every range); the
/// central difference of `U` (step 1e-7 d) against `m_i a_i`, within 1e-6 of the largest force.
fn force_is_minus_grad_potential<S: Space, M: SurfaceTension<S> + Clone>(model: M, name: &str) {
    let rho = 1000.0;
    let mut pos = lattice::cell_centred_lattice::<S>(S::Vector::ZERO, [4; 3], real::<S>(D));
    for (k, x) in pos.iter_mut().enumerate() {
        let c = x.to_components();
        let j = |s: usize| real::<S>(0.3 * D * ((k * 7919 + s * 104_729) % 1000) as f64 / 1000.0 - 0.15 * D);
        *x = S::Vector::from_components([c[0] + j(1), c[1] + j(2) + real::<S>(1.2 * D), c[2] + j(3)]);
    }
    let wall = lattice::cell_centred_lattice::<S>(S::Vector::ZERO, [4, 1, 4], real::<S>(D));
    let mut m = calibrated::<S, _>(model, rho);
    let n = pos.len();
    let all_wall: Vec<Vec<u32>> = (0..n).map(|_| (0..wall.len() as u32).collect()).collect();
    let wall_csr = Csr::from_lists(&all_wall);
    let views = [WallView { pos: &wall, neighbors: &wall_csr, wetting: Wetting::ContactAngle(60.0) }];
    let acc = accelerations::<S, _>(&mut m, &pos, rho, &views);
    let mass = rho * D.powi(S::DIM as i32);
    let f_max = acc.iter().map(|a| a.length().to_f64() * mass).fold(0.0, f64::max);
    assert!(f_max > 0.0);
    let step = 1e-7 * D;
    let mut worst = 0.0f64;
    for i in 0..n {
        for k in 0..S::DIM {
            let mut shifted = |s: f64| {
                let mut p = pos.clone();
                let mut c = p[i].to_components();
                c[k] += real::<S>(s);
                p[i] = S::Vector::from_components(c);
                potential::<S, _>(&mut m, &p, &wall, rho)
            };
            let grad = (shifted(step) - shifted(-step)) / (2.0 * step);
            let force = acc[i].to_components()[k].to_f64() * mass;
            worst = worst.max((force + grad).abs());
        }
    }
    assert!(worst <= 1e-6 * f_max, "{name}: |F + dU/dx| = {worst:e} against max |F| = {f_max:e}");
}

#[test]
fn pair_forces_are_minus_the_gradient_of_the_potential_energy() {
    force_is_minus_grad_potential::<D2<f64>, _>(Kondo::new(1.0).unwrap(), "kondo 2D");
    force_is_minus_grad_potential::<D3<f64>, _>(Kondo::new(1.0).unwrap(), "kondo 3D");
    // Akinci's curvature term has no potential: off here.
    let akinci = Akinci::new(1.0).unwrap().with_curvature_weight(0.0).unwrap();
    force_is_minus_grad_potential::<D2<f64>, _>(akinci, "akinci 2D");
    force_is_minus_grad_potential::<D3<f64>, _>(akinci, "akinci 3D");
    // Out of range: no energy; no model: zero.
    let mut k = calibrated::<D2<f64>, _>(Kondo::new(1.0).unwrap(), 1000.0);
    let far = pair_x::<D2<f64>>(2.0 * RE);
    assert_eq!(potential::<D2<f64>, _>(&mut k, &far, &[], 1000.0), 0.0);
    let near = pair_x::<D2<f64>>(D);
    let bound = potential::<D2<f64>, _>(&mut k, &near, &[], 1000.0);
    let c = k.coefficient().unwrap();
    assert!((bound + c * kondo_shape(D, D, RE)).abs() <= 1e-12 * bound.abs(), "{bound}");
    assert!(bound < 0.0, "a pair at d is bound");
    assert_eq!(potential::<D2<f64>, _>(&mut NoSurfaceTension, &near, &[], 1000.0), 0.0);
}

/// [`SurfaceContext::wall_contact`] of one fluid particle at `x` over wall sets (all pairs
/// within 2h = `RE` listed), each `(positions, contact angle in deg)`.
fn contact_at<S: Space>(x: S::Vector, walls: &[(Vec<S::Vector>, f64)]) -> Option<WallContact<S>> {
    let pos = [x];
    let lists: Vec<Csr> = walls
        .iter()
        .map(|(w, _)| {
            let near =
                (0..w.len() as u32).filter(|&k| (w[k as usize] - x).length() < real::<S>(RE)).collect();
            Csr::from_lists(&[near])
        })
        .collect();
    let views: Vec<WallView<'_, S>> = walls
        .iter()
        .zip(&lists)
        .map(|((w, theta), l)| WallView { pos: w, neighbors: l, wetting: Wetting::ContactAngle(*theta) })
        .collect();
    let own = Csr::from_lists(&[vec![0]]);
    let (mass, density) = ([real::<S>(1000.0 * D.powi(S::DIM as i32))], [real::<S>(1000.0)]);
    let periodic = Periodicity::<S>::none();
    let kernel = WendlandC4::<S>::new(real::<S>(RE / 2.0)).unwrap();
    let ctx = SurfaceContext::new(&pos, &mass, &density, &own, &views, &periodic, Par::Seq);
    ctx.wall_contact(&kernel, real::<S>(D.powi(S::DIM as i32)), 0)
}

fn wall_contact_over_a_flat_wall<S: Space>() {
    // Three wall layers below y = 0 (2D) or z = 0 (3D), 9 particles wide, one column under
    // the origin; the last axis points up.
    let up = S::DIM - 1;
    let mut origin = [-4.5 * D; 3];
    origin[up] = -3.0 * D;
    let mut counts = [9; 3];
    counts[up] = 3;
    let slab = lattice::cell_centred_lattice::<S>(
        S::Vector::from_components(origin.map(real::<S>)),
        counts,
        real::<S>(D),
    );
    let at = |offset: f64, height: f64| {
        let mut c = [0.0; 3];
        c[0] = offset * D;
        c[up] = height * D;
        S::Vector::from_components(c.map(real::<S>))
    };
    let f = |x: S::Real| x.to_f64();
    // Over the column, 1.2 d above its top particle (at -0.5 d): the normal is `up` by symmetry.
    let c = contact_at::<S>(at(0.0, 0.7), &[(slab.clone(), 120.0)]).expect("the wall is within 2h");
    for k in 0..S::DIM {
        let want = if k == up { 1.0 } else { 0.0 };
        assert!((f(c.normal[k]) - want).abs() < 1e-6, "normal {:?}", c.normal);
    }
    assert!((f(c.distance) - 1.2 * D).abs() < 1e-6 * D && (f(c.height) - 1.2 * D).abs() < 1e-6 * D);
    assert!((c.cos_theta + 0.5).abs() < 1e-12, "cos 120 deg: {}", c.cos_theta);
    // 0.3 d along the wall: the nearest particle is the same, the normal still nearly up.
    let c = contact_at::<S>(at(0.3, 0.7), &[(slab.clone(), 120.0)]).unwrap();
    assert!((f(c.distance) - (1.2f64.powi(2) + 0.09).sqrt() * D).abs() < 1e-6 * D);
    // (The lattice tilts the normal slightly: the height, along it, is 1.2 d to 1 %.)
    assert!(f(c.normal[up]) > 0.999, "normal {:?}", c.normal);
    assert!((f(c.height) - 1.2 * D).abs() < 1e-2 * D, "height {}", f(c.height) / D);
    // A second set of one particle beside the fluid particle: the slab, with more particles
    // in the support, sets the angle; the lone particle tilts the normal away from it.
    let lone = vec![at(1.5, 0.7)];
    let c = contact_at::<S>(at(0.0, 0.7), &[(lone.clone(), 30.0), (slab.clone(), 120.0)]).unwrap();
    assert!((c.cos_theta + 0.5).abs() < 1e-12 && f(c.normal[0]) < 0.0);
    // The lone particle alone: its angle, its direction (normal along -x, the height 1.5 d
    // along it).
    let c = contact_at::<S>(at(0.0, 0.7), &[(lone, 30.0)]).unwrap();
    assert!((c.cos_theta - 30f64.to_radians().cos()).abs() < 1e-12);
    assert!((f(c.normal[0]) + 1.0).abs() < 1e-6 && (f(c.height) - 1.5 * D).abs() < 1e-6 * D);
    // No wall particle within 2h, or no wall: none.
    assert!(contact_at::<S>(at(0.0, 2.0), &[(slab, 120.0)]).is_none());
    assert!(contact_at::<S>(at(0.0, 0.7), &[]).is_none());
}

#[test]
fn wall_contact_finds_the_normal_the_nearest_particle_and_the_angle() {
    wall_contact_over_a_flat_wall::<D2<f64>>();
    wall_contact_over_a_flat_wall::<D3<f64>>();
    wall_contact_over_a_flat_wall::<D2<f32>>();
}

/// [`SurfaceContext::free_surface_normal`] of every particle of `pos` (all pairs within
/// 2h = `RE` listed, volumes d^D) by `test`.
fn surface_normals_of<S: Space>(pos: &[S::Vector], test: &FreeSurfaceTest) -> Vec<Option<S::Vector>> {
    let n = pos.len();
    let lists: Vec<Vec<u32>> = (0..n)
        .map(|i| (0..n as u32).filter(|&j| (pos[j as usize] - pos[i]).length() < real::<S>(RE)).collect())
        .collect();
    let csr = Csr::from_lists(&lists);
    let (mass, density) = (vec![real::<S>(1000.0 * D.powi(S::DIM as i32)); n], vec![real::<S>(1000.0); n]);
    let periodic = Periodicity::<S>::none();
    let kernel = WendlandC4::<S>::new(real::<S>(RE / 2.0)).unwrap();
    let ctx = SurfaceContext::new(pos, &mass, &density, &csr, &[], &periodic, Par::Seq);
    (0..n).map(|i| ctx.free_surface_normal(&kernel, real::<S>(D), test, i)).collect()
}

fn free_surface_of_a_block<S: Space>() {
    // A lattice block of `m` particles a side: its outer layer is the free surface, every
    // particle of it with a normal pointing out through its faces; nothing inside is.
    let m = if S::DIM == 2 { 8 } else { 6 };
    let pos = lattice::cell_centred_lattice::<S>(S::Vector::ZERO, [m; 3], real::<S>(D));
    let normals = surface_normals_of::<S>(&pos, &FreeSurfaceTest::default());
    let centre = 0.5 * m as f64 * D;
    for (x, n) in pos.iter().zip(&normals) {
        let c = x.to_components().map(Real::to_f64);
        // Outward direction: the sum of the unit axes of the faces the particle lies on.
        let mut out = [0.0f64; 3];
        for k in 0..S::DIM {
            if c[k] < D {
                out[k] = -1.0;
            } else if c[k] > (m as f64 - 1.0) * D {
                out[k] = 1.0;
            }
        }
        let len = out.iter().map(|v| v * v).sum::<f64>().sqrt();
        match n {
            None => assert!(len == 0.0, "outer particle at {c:?} not found on the surface"),
            Some(n) => {
                assert!(len > 0.0, "inner particle at {c:?} found on the surface");
                let n = n.to_components().map(Real::to_f64);
                assert!(((0..3).map(|k| n[k] * n[k]).sum::<f64>() - 1.0).abs() < 1e-5, "not unit: {n:?}");
                let cos = (0..3).map(|k| n[k] * out[k]).sum::<f64>() / len;
                assert!(cos > 0.95, "normal {n:?} at {c:?} against {out:?}");
                // Near a face's centre line the normal is nearly the face's.
                let on_axis = (0..S::DIM).filter(|&k| out[k] == 0.0).all(|k| (c[k] - centre).abs() < 0.6 * D);
                if len == 1.0 && on_axis {
                    assert!(cos > 0.99, "normal {n:?} at {c:?} against {out:?}");
                }
            }
        }
    }
    // A particle placed 0.1 d outside a face particle (a pair closed up; the kernel gradient
    // vanishes at r = 0, so the face particle's gradient still passes the gate, |g| h = 0.34)
    // does not cover it (closer than the default 0.6 d), and does with a covering distance
    // of 0.05 d. One 1 d out is the new outer row: the face particle is then inside.
    let mid = (m / 2) as f64 + 0.5;
    let face = pos
        .iter()
        .position(|x| {
            let c = x.to_components().map(|v| v.to_f64() / D);
            c[0] < 1.0 && (1..S::DIM).all(|k| (c[k] - mid).abs() < 0.1)
        })
        .unwrap();
    for (gap, cover_min, still_surface) in [(0.1, 0.6, true), (0.1, 0.05, false), (1.0, 0.6, false)] {
        let mut more = pos.clone();
        let mut c = pos[face].to_components();
        c[0] -= real::<S>(gap * D);
        more.push(S::Vector::from_components(c));
        let test = FreeSurfaceTest::new(0.2, core::f64::consts::FRAC_PI_4, cover_min).unwrap();
        let normals = surface_normals_of::<S>(&more, &test);
        assert_eq!(normals[face].is_some(), still_surface, "gap {gap} d, cover_min {cover_min}");
        // The added particle is on the surface, facing out along -x.
        let n = normals[more.len() - 1].expect("the outermost particle").to_components();
        assert!(n[0].to_f64() < -0.9, "{:?}", n[0].to_f64());
    }
}

#[test]
fn free_surface_is_the_outer_layer_of_a_block() {
    free_surface_of_a_block::<D2<f64>>();
    free_surface_of_a_block::<D3<f64>>();
    free_surface_of_a_block::<D2<f32>>();
}

#[test]
fn free_surface_test_refuses_bad_parameters() {
    let (gate, cone, cover) = FreeSurfaceTest::default().parameters();
    assert_eq!((gate, cone, cover), (0.2, core::f64::consts::FRAC_PI_4, 0.6));
    assert!(FreeSurfaceTest::new(gate, cone, cover).is_ok());
    for (g, c, m, what) in [
        (-0.1, cone, cover, "gradient gate"),
        (f64::NAN, cone, cover, "gradient gate"),
        (gate, 0.0, cover, "cone half-angle (rad)"),
        (gate, 2.0, cover, "cone half-angle (rad)"),
        (gate, cone, f64::INFINITY, "covering distance (spacings)"),
    ] {
        match FreeSurfaceTest::new(g, c, m) {
            Err(SurfaceTensionError::InvalidSurfaceTest { what: w, .. }) => assert_eq!(w, what),
            other => panic!("{g}, {c}, {m}: {other:?}"),
        }
    }
}
