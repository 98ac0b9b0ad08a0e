//! Droplets as connected components, and holdup-site coincidence between two runs.

use sph_core::{Csr, NeighborList, Par, Periodicity, Real, Space, Vector};
use sph_neighbors::CellGrid;

use crate::error::{PostError, positive, same_len};

/// One droplet: a connected set of liquid particles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Droplet {
    /// Sum of the particle volumes, m^3 (m^2 in 2D).
    pub volume: f64,
    /// Number of particles.
    pub particles: usize,
    /// Volume-weighted mean position, m (unused components 0; plain mean, not wrapped across
    /// periodic boundaries).
    pub centroid: [f64; 3],
}

/// The droplets of a particle set.
#[derive(Clone, Debug, PartialEq)]
pub struct Droplets {
    /// Droplet index of every particle (into [`Droplets::droplets`]).
    pub label: Vec<u32>,
    /// The droplets, largest volume first (ties: lowest particle index first).
    pub droplets: Vec<Droplet>,
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let p = parent[i as usize];
        parent[i as usize] = parent[p as usize];
        i = p;
    }
    i
}

/// Droplets of the particles at `pos` (m) with volumes `volume` (m^3; e.g. `m / rho`, or
/// `pi d^3 / 6` per physics.md §A.7): connected components of the graph linking every pair
/// closer than `link` (m, physics.md uses 2h), by union-find over a cell-grid neighbor search.
/// Periodic axes of `periodic` link across the boundary.
///
/// Errors: [`PostError::LengthMismatch`], [`PostError::NotPositive`] (link),
/// [`PostError::NotFinite`] (a position or volume), [`PostError::Neighbors`].
pub fn droplets<S: Space>(
    pos: &[S::Vector],
    volume: &[S::Real],
    link: f64,
    periodic: &Periodicity<S>,
) -> Result<Droplets, PostError> {
    same_len("volume", volume.len(), pos.len())?;
    positive("link length", link)?;
    if let Some(index) = pos.iter().position(|x| !x.is_finite()) {
        return Err(PostError::NotFinite { what: "position", index });
    }
    if let Some(index) = volume.iter().position(|v| !v.is_finite()) {
        return Err(PostError::NotFinite { what: "volume", index });
    }
    let n = pos.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    if n > 0 {
        let mut grid = CellGrid::new(S::Real::from_f64(link), *periodic)?;
        grid.rebuild(pos)?;
        let mut csr = Csr::default();
        grid.query_into(pos, Par::Rayon, &mut csr)?;
        let link2 = S::Real::from_f64(link * link);
        for i in 0..n {
            for &j in csr.neighbors(i) {
                if (j as usize) <= i
                    || periodic.displacement(pos[i], pos[j as usize]).length_squared() >= link2
                {
                    continue;
                }
                let (a, b) = (find(&mut parent, i as u32), find(&mut parent, j));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
    }
    // Roots in order of first appearance, then sorted by volume.
    let mut root_index = vec![u32::MAX; n];
    let mut acc: Vec<(f64, usize, [f64; 3], usize)> = Vec::new();
    let mut label = vec![0u32; n];
    for i in 0..n {
        let r = find(&mut parent, i as u32) as usize;
        if root_index[r] == u32::MAX {
            root_index[r] = acc.len() as u32;
            acc.push((0.0, 0, [0.0; 3], i));
        }
        let k = root_index[r] as usize;
        let v = volume[i].to_f64();
        let c = pos[i].to_components();
        acc[k].0 += v;
        acc[k].1 += 1;
        for a in 0..3 {
            acc[k].2[a] += v * c[a].to_f64();
        }
        label[i] = k as u32;
    }
    let mut order: Vec<usize> = (0..acc.len()).collect();
    order.sort_by(|&a, &b| acc[b].0.total_cmp(&acc[a].0).then(acc[a].3.cmp(&acc[b].3)));
    let mut rank = vec![0u32; acc.len()];
    for (r, &k) in order.iter().enumerate() {
        rank[k] = r as u32;
    }
    for l in &mut label {
        *l = rank[*l as usize];
    }
    let droplets = order
        .iter()
        .map(|&k| {
            let (v, particles, s, _) = acc[k];
            let centroid = if v > 0.0 { s.map(|x| x / v) } else { [0.0; 3] };
            Droplet { volume: v, particles, centroid }
        })
        .collect();
    Ok(Droplets { label, droplets })
}

/// Holdup-site coincidence of two runs (physics.md §A.7, the paper's Fig. 6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coincidence {
    /// `f_site = V_coinc / V_ref`: volume of the other run's holdup particles lying within the
    /// radius of some reference holdup particle, over the reference holdup volume.
    pub site: f64,
    /// `f_off = (V_other - V_coinc) / V_ref`: the other run's holdup volume elsewhere.
    pub off: f64,
}

/// How much of `other`'s holdup (positions m, volumes m^3) sits at `reference`'s holdup sites:
/// an `other` particle coincides if a reference particle lies within `radius` (m; physics.md
/// uses h, test 2h). `reference_volume` is the reference run's holdup volume V_ref (m^3).
///
/// Errors: [`PostError::LengthMismatch`], [`PostError::NotPositive`] (radius, reference
/// volume), [`PostError::Neighbors`].
pub fn coincidence<S: Space>(
    reference: &[S::Vector],
    reference_volume: f64,
    other: &[S::Vector],
    other_volume: &[S::Real],
    radius: f64,
    periodic: &Periodicity<S>,
) -> Result<Coincidence, PostError> {
    same_len("other volume", other_volume.len(), other.len())?;
    positive("coincidence radius", radius)?;
    positive("reference holdup volume", reference_volume)?;
    let total: f64 = other_volume.iter().map(|v| v.to_f64()).sum();
    let mut coinc = 0.0;
    if !reference.is_empty() && !other.is_empty() {
        let mut grid = CellGrid::new(S::Real::from_f64(radius), *periodic)?;
        grid.rebuild(reference)?;
        let mut csr = Csr::default();
        grid.query_into(other, Par::Rayon, &mut csr)?;
        let r2 = S::Real::from_f64(radius * radius);
        for (i, x) in other.iter().enumerate() {
            let hit = csr
                .neighbors(i)
                .iter()
                .any(|&j| periodic.displacement(*x, reference[j as usize]).length_squared() <= r2);
            if hit {
                coinc += other_volume[i].to_f64();
            }
        }
    }
    Ok(Coincidence { site: coinc / reference_volume, off: (total - coinc) / reference_volume })
}
