//! Packed beds of coke-like pieces: random shapes, settled under gravity, sampled as wall
//! particles (physics.md §A.8; the paper's 15 shapes x 40 copies in a 0.2 m box).
//!
//! A piece is a rigid cluster of overlapping spheres (a lumpy, irregular body whose signed
//! distance is exact and cheap). [`generate_bed`] draws the shapes, drops the pieces at random
//! positions and rotations above the box and lets them settle with a soft-sphere contact model
//! (linear spring-dashpot normal force, viscous tangential damping, rigid-body translation and
//! rotation) until they rest on each other. Everything follows from the seed.

use sph_core::glam::{DQuat, DVec3};
use sph_core::{Csr, D3, NeighborList, Par, Periodicity};
use sph_neighbors::CellGrid;

use crate::GeometryError;
use crate::mesh::TriMesh;

/// SplitMix64: a small, seedable, reproducible generator (Steele, Lea & Flood 2014).
#[derive(Clone, Debug)]
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// A uniformly random rotation (Shoemake 1992).
    fn rotation(&mut self) -> DQuat {
        let (u1, u2, u3) = (self.uniform(), self.uniform(), self.uniform());
        let tau = core::f64::consts::TAU;
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        DQuat::from_xyzw(
            a * (tau * u2).sin(),
            a * (tau * u2).cos(),
            b * (tau * u3).sin(),
            b * (tau * u3).cos(),
        )
        .normalize()
    }
}

/// One rigid piece: spheres (centre offset in the body frame, m; radius, m) placed at
/// `center` with `rotation`.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// Body-frame origin in the world, m.
    pub center: DVec3,
    /// Body-to-world rotation.
    pub rotation: DQuat,
    /// Index of the shape this piece copies.
    pub shape: usize,
    /// The spheres in the body frame: (offset, radius), m.
    pub spheres: Vec<(DVec3, f64)>,
}

impl Piece {
    /// The spheres in the world frame: (centre, radius), m.
    pub fn world_spheres(&self) -> impl Iterator<Item = (DVec3, f64)> + '_ {
        self.spheres.iter().map(|&(c, r)| (self.center + self.rotation * c, r))
    }

    /// Signed distance of `x` (m) to the piece's surface, m: negative inside.
    pub fn signed_distance(&self, x: DVec3) -> f64 {
        self.world_spheres().map(|(c, r)| (x - c).length() - r).fold(f64::INFINITY, f64::min)
    }

    /// The piece as a triangle mesh: one icosphere ([`TriMesh::icosphere`], `subdivisions`
    /// levels) per sphere. The shells overlap; [`crate::mesh::sample_meshes`] and STL viewers
    /// treat the overlap as inside.
    pub fn to_mesh(&self, subdivisions: u32) -> TriMesh {
        let mut mesh = TriMesh::default();
        for (c, r) in self.world_spheres() {
            mesh.append(&TriMesh::icosphere(c, r, subdivisions));
        }
        mesh
    }

    /// Bounding sphere (world centre, radius), m.
    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        let r = self.spheres.iter().map(|&(c, r)| c.length() + r).fold(0.0, f64::max);
        (self.center, r)
    }
}

/// What to generate. The defaults are the paper's bed (physics.md §A.8): 15 shapes x 40 copies
/// in a 0.2 m cube, pieces of 24 mm equivalent diameter (the size that fills about 55 % of the
/// box at a porosity near 0.45; the paper does not give it).
#[derive(Clone, Debug, PartialEq)]
pub struct BedSpec {
    /// Box lower corner, m.
    pub lo: DVec3,
    /// Box upper corner, m (the top is open; z is up).
    pub hi: DVec3,
    /// Number of distinct random shapes (>= 1; default 15).
    pub shapes: usize,
    /// Copies of each shape (>= 1; default 40).
    pub copies: usize,
    /// Mean equivalent-volume diameter of a piece, m (> 0; default 0.024); each shape draws
    /// its own within +-20 %.
    pub size: f64,
    /// Seed of every random choice.
    pub seed: u64,
    /// Upper bound on settling steps (default 60,000).
    pub max_steps: usize,
}

impl Default for BedSpec {
    fn default() -> Self {
        Self {
            lo: DVec3::ZERO,
            hi: DVec3::splat(0.2),
            shapes: 15,
            copies: 40,
            size: 0.024,
            seed: 1,
            max_steps: 60_000,
        }
    }
}

/// Figures of a generated bed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BedReport {
    /// Void fraction of the bed's core (half a piece size away from the side walls and the
    /// floor, below 80 % of the bed height: wall layers and the rough top are looser than the
    /// bulk), by lattice counting at size/12.
    pub porosity: f64,
    /// Bed height: highest piece surface above the box floor, m.
    pub height: f64,
    /// Mean equivalent-volume diameter `(6 V / pi)^(1/3)` of the pieces, m.
    pub equivalent_diameter: f64,
    /// Mean sphericity `pi^(1/3) (6 V)^(2/3) / A` of the pieces (1 for a sphere).
    pub sphericity: f64,
    /// Largest overlap of two pieces' spheres after settling, m.
    pub max_overlap: f64,
    /// Settling steps taken.
    pub steps: usize,
    /// Largest piece speed at the end of settling, m/s.
    pub final_speed: f64,
}

/// A settled bed.
#[derive(Clone, Debug, PartialEq)]
pub struct Bed {
    /// The pieces.
    pub pieces: Vec<Piece>,
    /// The box, m.
    pub lo: DVec3,
    /// The box, m.
    pub hi: DVec3,
    /// Figures.
    pub report: BedReport,
}

/// Volume (m^3) and surface area (m^2) of a sphere cluster by lattice counting at spacing
/// `h` (m): volume from the points inside, area from those within `h` of the surface.
fn volume_and_area(spheres: &[(DVec3, f64)], h: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
    for &(c, r) in spheres {
        lo = lo.min(c - DVec3::splat(r + 2.0 * h));
        hi = hi.max(c + DVec3::splat(r + 2.0 * h));
    }
    let n = ((hi - lo) / h).ceil();
    let (mut inside, mut shell) = (0usize, 0usize);
    for i in 0..n.x as usize {
        for j in 0..n.y as usize {
            for k in 0..n.z as usize {
                let x = lo + DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * h;
                let s = spheres.iter().map(|&(c, r)| (x - c).length() - r).fold(f64::INFINITY, f64::min);
                inside += usize::from(s < 0.0);
                shell += usize::from(s.abs() < 0.5 * h);
            }
        }
    }
    let cell = h * h * h;
    (inside as f64 * cell, shell as f64 * cell / h)
}

/// A random lumpy shape of equivalent diameter `size` (m): 4 to 8 spheres inside an ellipsoid
/// of random aspect ratio, rescaled to the size, body origin at the volume centroid.
fn random_shape(rng: &mut Rng, size: f64) -> Vec<(DVec3, f64)> {
    let k = 4 + (rng.next_u64() % 5) as usize;
    let axes = DVec3::new(1.0, rng.range(0.55, 1.0), rng.range(0.45, 0.9));
    let mut spheres: Vec<(DVec3, f64)> = (0..k)
        .map(|_| {
            let u = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            (u * axes * 0.45, rng.range(0.35, 0.55))
        })
        .collect();
    // Rescale so that the equivalent diameter is `size`.
    let (v, _) = volume_and_area(&spheres, 0.04);
    let scale = size / (6.0 * v / core::f64::consts::PI).cbrt();
    for s in &mut spheres {
        *s = (s.0 * scale, s.1 * scale);
    }
    let centroid = spheres.iter().map(|s| s.0).sum::<DVec3>() / spheres.len() as f64;
    for s in &mut spheres {
        s.0 -= centroid;
    }
    spheres
}

/// Generates and settles a bed.
///
/// Errors: [`GeometryError::ExtentNotPositive`] for an empty box,
/// [`GeometryError::SpacingNotPositive`] for a non-positive size, [`GeometryError::Empty`] for
/// zero shapes or copies.
pub fn generate_bed(spec: &BedSpec) -> Result<Bed, GeometryError> {
    for axis in 0..3 {
        let extent = spec.hi[axis] - spec.lo[axis];
        if !(extent.is_finite() && extent > 0.0) {
            return Err(GeometryError::ExtentNotPositive { axis, extent });
        }
    }
    if !(spec.size.is_finite() && spec.size > 0.0) {
        return Err(GeometryError::SpacingNotPositive { spacing: spec.size });
    }
    if spec.shapes == 0 || spec.copies == 0 {
        return Err(GeometryError::Empty);
    }
    let mut rng = Rng(spec.seed);
    let shapes: Vec<Vec<(DVec3, f64)>> = (0..spec.shapes)
        .map(|_| {
            let size = spec.size * rng.range(0.8, 1.2);
            random_shape(&mut rng, size)
        })
        .collect();
    // Drop positions: a loose lattice above the box floor, one piece per cell, shuffled.
    let n = spec.shapes * spec.copies;
    let cell = 1.1 * spec.size * 1.2;
    let extent = spec.hi - spec.lo;
    let (nx, ny) = (((extent.x / cell).floor() as usize).max(1), ((extent.y / cell).floor() as usize).max(1));
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    let mut pieces: Vec<Piece> = Vec::with_capacity(n);
    for (slot, &p) in order.iter().enumerate() {
        let (ix, iy, iz) = (slot % nx, (slot / nx) % ny, slot / (nx * ny));
        let jitter = DVec3::new(rng.range(-0.1, 0.1), rng.range(-0.1, 0.1), rng.range(-0.1, 0.1)) * cell;
        let center = spec.lo
            + DVec3::new(
                (ix as f64 + 0.5) * extent.x / nx as f64,
                (iy as f64 + 0.5) * extent.y / ny as f64,
                (iz as f64 + 0.6) * cell,
            )
            + jitter;
        let shape = p % spec.shapes;
        pieces.push(Piece { center, rotation: rng.rotation(), shape, spheres: shapes[shape].clone() });
    }
    let (steps, final_speed) = settle(&mut pieces, spec);
    let report = measure(&pieces, spec, &shapes, steps, final_speed);
    Ok(Bed { pieces, lo: spec.lo, hi: spec.hi, report })
}

/// Soft-sphere settling of rigid sphere clusters under gravity in the open-top box.
fn settle(pieces: &mut [Piece], spec: &BedSpec) -> (usize, f64) {
    let g = DVec3::new(0.0, 0.0, -9.81);
    let rho = 1000.0; // the settling is quasi-static; the density only scales time
    let n = pieces.len();
    let mass: Vec<f64> = pieces
        .iter()
        .map(|p| {
            rho * core::f64::consts::PI / 6.0
                * spec.size.powi(3)
                * (p.bounding_sphere().1 / (0.5 * spec.size)).min(1.5)
        })
        .collect();
    let m_ref = rho * core::f64::consts::PI / 6.0 * spec.size.powi(3);
    // Stiffness: the weight of 5 pieces compresses a contact by 1 % of the size.
    let k = 5.0 * m_ref * 9.81 / (0.01 * spec.size);
    let dt = 0.03 * (m_ref / k).sqrt();
    // Normal damping near critical; a strong tangential viscous damping stands in for
    // friction (pieces creep down slopes at about 1e-3 g sin(slope) / sqrt(k / m)).
    let c_n = 1.0 * (k * m_ref).sqrt();
    let c_t = 3.0 * c_n;
    let inertia: Vec<f64> =
        pieces.iter().zip(&mass).map(|(p, m)| 0.4 * m * p.bounding_sphere().1.powi(2).max(1e-30)).collect();
    let mut vel = vec![DVec3::ZERO; n];
    let mut omega = vec![DVec3::ZERO; n];
    let r_max = pieces.iter().flat_map(|p| p.spheres.iter().map(|s| s.1)).fold(0.0, f64::max);
    let owner: Vec<usize> =
        pieces.iter().enumerate().flat_map(|(i, p)| core::iter::repeat_n(i, p.spheres.len())).collect();
    let radii: Vec<f64> = pieces.iter().flat_map(|p| p.spheres.iter().map(|s| s.1)).collect();
    let mut grid = CellGrid::<D3<f64>>::new(2.0 * r_max, Periodicity::none()).expect("positive radius");
    let mut csr = Csr::default();
    let mut centers: Vec<DVec3> = Vec::with_capacity(owner.len());
    let mut force = vec![DVec3::ZERO; n];
    let mut torque = vec![DVec3::ZERO; n];
    let mut speed = f64::INFINITY;
    let mut step = 0;
    let quiet = 1e-2 * (9.81 * spec.size).sqrt();
    while step < spec.max_steps {
        centers.clear();
        for p in pieces.iter() {
            centers.extend(p.world_spheres().map(|s| s.0));
        }
        if step % 10 == 0 {
            grid.rebuild(&centers).expect("finite sphere centres");
        }
        grid.query_into(&centers, if centers.len() > 5000 { Par::Rayon } else { Par::Seq }, &mut csr)
            .expect("grid built from these centres");
        for (i, m) in mass.iter().enumerate() {
            // Gravity and a drag with a 0.05 s time constant that bleeds off the kinetic energy.
            force[i] = (g - vel[i] / 0.05) * *m;
            torque[i] = -omega[i] * inertia[i] / 0.05;
        }
        let contact = |n_hat: DVec3, overlap: f64, v_rel: DVec3| -> DVec3 {
            let vn = v_rel.dot(n_hat);
            n_hat * (k * overlap - c_n * vn).max(0.0) - (v_rel - n_hat * vn) * c_t
        };
        for s in 0..centers.len() {
            let i = owner[s];
            let pi = centers[s];
            let vi_at = |p: DVec3| vel[i] + omega[i].cross(p - pieces[i].center);
            // Sphere-sphere.
            for &t in csr.neighbors(s) {
                let t = t as usize;
                let j = owner[t];
                if j <= i {
                    continue;
                }
                let d = pi - centers[t];
                let dist = d.length();
                let overlap = radii[s] + radii[t] - dist;
                if overlap > 0.0 && dist > 0.0 {
                    let n_hat = d / dist;
                    let cp = centers[t] + n_hat * (radii[t] - 0.5 * overlap);
                    let v_rel = vi_at(cp) - (vel[j] + omega[j].cross(cp - pieces[j].center));
                    let f = contact(n_hat, overlap, v_rel);
                    force[i] += f;
                    force[j] -= f;
                    torque[i] += (cp - pieces[i].center).cross(f);
                    torque[j] -= (cp - pieces[j].center).cross(f);
                }
            }
            // Box floor and side walls (open top).
            for axis in 0..3 {
                for (side, wall) in [(1.0, spec.lo[axis]), (-1.0, spec.hi[axis])] {
                    if axis == 2 && side < 0.0 {
                        continue;
                    }
                    let overlap = radii[s] - side * (pi[axis] - wall);
                    if overlap > 0.0 {
                        let mut n_hat = DVec3::ZERO;
                        n_hat[axis] = side;
                        let cp = pi - n_hat * radii[s];
                        let f = contact(n_hat, overlap, vi_at(cp));
                        force[i] += f;
                        torque[i] += (cp - pieces[i].center).cross(f);
                    }
                }
            }
        }
        speed = advance(pieces, &mut vel, &mut omega, (&force, &torque), (&mass, &inertia), dt);
        step += 1;
        if step > 2000 && speed < quiet {
            break;
        }
    }
    (step, speed)
}

/// One symplectic-Euler step of every piece; returns the largest speed, m/s.
fn advance(
    pieces: &mut [Piece],
    vel: &mut [DVec3],
    omega: &mut [DVec3],
    (force, torque): (&[DVec3], &[DVec3]),
    (mass, inertia): (&[f64], &[f64]),
    dt: f64,
) -> f64 {
    let mut speed = 0.0f64;
    for (i, p) in pieces.iter_mut().enumerate() {
        vel[i] += force[i] / mass[i] * dt;
        omega[i] += torque[i] / inertia[i] * dt;
        p.center += vel[i] * dt;
        let w = omega[i] * dt;
        if w.length_squared() > 0.0 {
            p.rotation = (DQuat::from_scaled_axis(w) * p.rotation).normalize();
        }
        speed = speed.max(vel[i].length());
    }
    speed
}

/// Porosity, height, sizes and overlaps of settled pieces.
fn measure(
    pieces: &[Piece],
    spec: &BedSpec,
    shapes: &[Vec<(DVec3, f64)>],
    steps: usize,
    final_speed: f64,
) -> BedReport {
    let h = spec.size / 12.0;
    let (mut d_eq, mut phi) = (0.0, 0.0);
    for s in shapes {
        let (v, a) = volume_and_area(s, spec.size / 40.0);
        d_eq += (6.0 * v / core::f64::consts::PI).cbrt();
        phi += core::f64::consts::PI.cbrt() * (6.0 * v).powf(2.0 / 3.0) / a;
    }
    let count = shapes.len() as f64;
    let top = pieces
        .iter()
        .flat_map(|p| p.world_spheres().map(|(c, r)| c.z + r).collect::<Vec<_>>())
        .fold(spec.lo.z, f64::max)
        .min(spec.hi.z.max(spec.lo.z));
    let height = top - spec.lo.z;
    // Void fraction of the box section up to the bed height, by lattice counting.
    let extent = DVec3::new(spec.hi.x - spec.lo.x, spec.hi.y - spec.lo.y, height);
    let n = (extent / h).ceil();
    let (mut solid, mut total) = (0usize, 0usize);
    let bound: Vec<(DVec3, f64)> = pieces.iter().map(Piece::bounding_sphere).collect();
    for i in 0..n.x as usize {
        for j in 0..n.y as usize {
            for k in 0..n.z as usize {
                let x = spec.lo + DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * h;
                // The core: half a piece from the side walls and the floor, below 80 % of the
                // height (wall layers and the rough top are looser than the bulk).
                let margin = 0.5 * spec.size;
                let off_wall = (0..2).all(|a| x[a] > spec.lo[a] + margin && x[a] < spec.hi[a] - margin);
                if x.z > spec.lo.z + 0.8 * height || x.z < spec.lo.z + margin || !off_wall {
                    continue;
                }
                total += 1;
                let inside = pieces
                    .iter()
                    .zip(&bound)
                    .any(|(p, &(c, r))| (x - c).length() < r && p.signed_distance(x) < 0.0);
                solid += usize::from(inside);
            }
        }
    }
    let mut max_overlap = 0.0f64;
    for (a, pa) in pieces.iter().enumerate() {
        for pb in &pieces[a + 1..] {
            let (ca, ra) = pa.bounding_sphere();
            let (cb, rb) = pb.bounding_sphere();
            if (ca - cb).length() > ra + rb {
                continue;
            }
            for (x, r) in pa.world_spheres() {
                for (y, q) in pb.world_spheres() {
                    max_overlap = max_overlap.max(r + q - (x - y).length());
                }
            }
        }
    }
    BedReport {
        porosity: if total > 0 { 1.0 - solid as f64 / total as f64 } else { 1.0 },
        height,
        equivalent_diameter: d_eq / count,
        sphericity: phi / count,
        max_overlap: max_overlap.max(0.0),
        steps,
        final_speed,
    }
}

impl Bed {
    /// The whole bed as one triangle mesh ([`Piece::to_mesh`] of every piece), e.g. for
    /// [`TriMesh::write_stl`].
    pub fn to_mesh(&self, subdivisions: u32) -> TriMesh {
        let mut mesh = TriMesh::default();
        for p in &self.pieces {
            mesh.append(&p.to_mesh(subdivisions));
        }
        mesh
    }

    /// Whether `x` (m) lies inside some piece.
    pub fn contains(&self, x: DVec3) -> bool {
        self.pieces.iter().any(|p| {
            let (c, r) = p.bounding_sphere();
            (x - c).length() < r && p.signed_distance(x) < 0.0
        })
    }

    /// Wall-particle positions of every piece: the points of the cubic lattice of spacing `d`
    /// (m) with a point at `origin + (i + 1/2) d` that lie inside a piece no deeper than
    /// `layers d` below its surface (the fluid's kernel support needs `layers >= 2h/d`). Only
    /// points inside the solid are taken, so a pore between two pieces stays open as long as it
    /// holds a lattice point. Points outside the box are dropped.
    pub fn wall_particles(&self, d: f64, layers: usize, origin: DVec3) -> Vec<DVec3> {
        let depth = layers as f64 * d;
        let mut out = Vec::new();
        for p in &self.pieces {
            let (c, r) = p.bounding_sphere();
            let lo = ((c - DVec3::splat(r) - origin) / d - 0.5).floor();
            let hi = ((c + DVec3::splat(r) - origin) / d - 0.5).ceil();
            for i in lo.x as i64..=hi.x as i64 {
                for j in lo.y as i64..=hi.y as i64 {
                    for k in lo.z as i64..=hi.z as i64 {
                        let x = origin + (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * d;
                        let s = p.signed_distance(x);
                        let in_box = (0..3).all(|a| x[a] > self.lo[a] && x[a] < self.hi[a]);
                        if s < 0.0 && s >= -depth && in_box {
                            out.push(x);
                        }
                    }
                }
            }
        }
        // A point inside two pieces appears once.
        out.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)).then(a.z.total_cmp(&b.z)));
        out.dedup();
        out
    }
}
