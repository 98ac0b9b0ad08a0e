//! Closed triangle meshes: STL import and export, and wall particles sampled inside them.
//!
//! A mesh comes from an STL file ([`TriMesh::read_stl`], ASCII or binary, through `stl_io`),
//! from a generated bed ([`crate::bed::Bed::to_mesh`]) or from code ([`TriMesh::new`],
//! [`TriMesh::icosphere`]). [`sample_meshes`] fills each closed mesh with wall particles on the
//! fluid lattice, down to a depth that covers the kernel support, and labels each particle with
//! the mesh (piece) it belongs to. Inside is decided by the winding number along a vertical ray
//! (signed crossings), so overlapping shells (a piece made of overlapping spheres) and either
//! global orientation are handled; a mesh with holes is refused.
//!
//! ```
//! use sph_boundary::mesh::{TriMesh, sample_meshes};
//! use sph_boundary::WallSet;
//! use sph_core::glam::DVec3;
//! // A piece from an STL file (here written first: a 10 mm sphere).
//! let path = std::env::temp_dir().join("sph-boundary-doc-piece.stl");
//! TriMesh::icosphere(DVec3::splat(0.01), 0.005, 3).write_stl(&path)?;
//! let piece = TriMesh::read_stl(&path)?;
//! assert_eq!(piece.open_edges(), 0);
//! // Wall particles on the fluid lattice (d = 1 mm), 3 layers deep, labelled by mesh.
//! let (walls, label) = sample_meshes(&[piece], 1e-3, 3, DVec3::ZERO)?;
//! assert!(walls.len() > 300 && label.iter().all(|&l| l == 0));
//! let wall = WallSet::<sph_core::D3<f64>>::new(walls)?; // ready for the builder
//! # std::fs::remove_file(&path).ok();
//! # Ok::<(), sph_boundary::GeometryError>(())
//! ```

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use sph_core::glam::DVec3;

use crate::GeometryError;

/// Most lattice points [`sample_meshes`] examines for one mesh.
pub const MAX_SAMPLE_POINTS: usize = 400_000_000;

/// A triangle mesh: vertices (m) and triangles as vertex indices, counter-clockwise seen from
/// outside for an outward orientation (either orientation samples the same).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// A mesh from vertices (m) and triangles (indices into `vertices`).
    ///
    /// Errors: [`GeometryError::NonFinitePosition`] (a vertex),
    /// [`GeometryError::MeshIndex`] (an index past the vertices).
    pub fn new(vertices: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<Self, GeometryError> {
        if let Some(index) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(GeometryError::NonFinitePosition { index });
        }
        for (triangle, t) in triangles.iter().enumerate() {
            if let Some(&index) = t.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(GeometryError::MeshIndex { triangle, index, vertices: vertices.len() });
            }
        }
        Ok(Self { vertices, triangles })
    }

    /// The vertices, m.
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// The triangles (vertex indices).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Appends another mesh (e.g. one piece of a bed).
    pub fn append(&mut self, other: &TriMesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    }

    /// A sphere of `radius` (m) at `center` (m): an icosahedron subdivided `subdivisions`
    /// times (20 x 4^s outward triangles), vertices on the sphere.
    pub fn icosphere(center: DVec3, radius: f64, subdivisions: u32) -> Self {
        let p = 1.618_033_988_749_895; // the golden ratio
        let mut v: Vec<DVec3> = [
            (-1.0, p, 0.0),
            (1.0, p, 0.0),
            (-1.0, -p, 0.0),
            (1.0, -p, 0.0),
            (0.0, -1.0, p),
            (0.0, 1.0, p),
            (0.0, -1.0, -p),
            (0.0, 1.0, -p),
            (p, 0.0, -1.0),
            (p, 0.0, 1.0),
            (-p, 0.0, -1.0),
            (-p, 0.0, 1.0),
        ]
        .iter()
        .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
        .collect();
        let mut t: Vec<[u32; 3]> = vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        for _ in 0..subdivisions {
            let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
            let mut midpoint = |a: u32, b: u32, v: &mut Vec<DVec3>| {
                *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    v.push(((v[a as usize] + v[b as usize]) * 0.5).normalize());
                    (v.len() - 1) as u32
                })
            };
            let mut next = Vec::with_capacity(t.len() * 4);
            for &[a, b, c] in &t {
                let ab = midpoint(a, b, &mut v);
                let bc = midpoint(b, c, &mut v);
                let ca = midpoint(c, a, &mut v);
                next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
            }
            t = next;
        }
        Self { vertices: v.into_iter().map(|x| center + x * radius).collect(), triangles: t }
    }

    /// Directed edges without their reverse: 0 for a closed, consistently oriented mesh.
    pub fn open_edges(&self) -> usize {
        let mut count: HashMap<(u32, u32), i64> = HashMap::new();
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if a == b {
                    continue;
                }
                *count.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
            }
        }
        count.values().map(|c| c.unsigned_abs() as usize).sum()
    }

    /// Enclosed volume, m^3 (divergence theorem; positive for an outward orientation).
    pub fn volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    /// Axis-aligned bounds (lo, hi), m; `None` for a mesh without triangles.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let mut it = self.triangles.iter().flatten().map(|&i| self.vertices[i as usize]);
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), x| (lo.min(x), hi.max(x))))
    }

    /// Whether `x` (m) lies inside the mesh (non-zero winding number along a vertical ray).
    pub fn contains(&self, x: DVec3) -> bool {
        let (ox, oy) = ray_offset(1.0);
        let (rx, ry) = (x.x + ox * 1e-9, x.y + oy * 1e-9);
        let winding: i32 = self
            .triangles
            .iter()
            .filter_map(|t| crossing(t.map(|i| self.vertices[i as usize]), rx, ry))
            .filter(|(z, _)| *z < x.z)
            .map(|(_, s)| s)
            .sum();
        winding != 0
    }

    /// Reads an STL file (ASCII or binary), m (STL stores f32; no unit conversion is made).
    ///
    /// Errors: [`GeometryError::Stl`] (the file cannot be opened or parsed; the message names
    /// the file), [`GeometryError::NonFinitePosition`].
    pub fn read_stl(path: &Path) -> Result<Self, GeometryError> {
        let bytes = std::fs::read(path)
            .map_err(|e| GeometryError::Stl { file: path.display().to_string(), message: e.to_string() })?;
        Self::from_stl_bytes(&bytes).map_err(|e| match e {
            GeometryError::Stl { message, .. } => {
                GeometryError::Stl { file: path.display().to_string(), message }
            }
            other => other,
        })
    }

    /// Parses STL bytes (ASCII or binary).
    ///
    /// Errors: [`GeometryError::Stl`] (malformed or truncated data, no triangles),
    /// [`GeometryError::NonFinitePosition`].
    pub fn from_stl_bytes(bytes: &[u8]) -> Result<Self, GeometryError> {
        let stl_err = |message: String| GeometryError::Stl { file: "STL data".into(), message };
        // A binary file states its triangle count: check it against the size before parsing,
        // so a corrupt count is an error rather than a huge allocation.
        if bytes.len() >= 84 && !bytes.starts_with(b"solid") {
            let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
            if 84 + 50 * n != bytes.len() {
                return Err(stl_err(format!(
                    "binary STL declares {n} triangles ({} bytes) but has {} bytes",
                    84 + 50 * n,
                    bytes.len()
                )));
            }
        }
        let mesh = std::panic::catch_unwind(|| stl_io::read_stl(&mut std::io::Cursor::new(bytes)))
            .map_err(|_| stl_err("malformed STL (the parser gave up)".into()))?
            .map_err(|e| stl_err(e.to_string()))?;
        if mesh.faces.is_empty() {
            return Err(stl_err("no triangles".into()));
        }
        let vertices =
            mesh.vertices.iter().map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)).collect();
        let triangles = mesh.faces.iter().map(|f| f.vertices.map(|i| i as u32)).collect();
        Self::new(vertices, triangles)
    }

    /// Writes the mesh as a binary STL file, atomically (temporary file, then rename).
    ///
    /// Errors: [`GeometryError::Stl`] (the file system refused; the message names the file).
    pub fn write_stl(&self, path: &Path) -> Result<(), GeometryError> {
        let io = |e: std::io::Error| GeometryError::Stl {
            file: path.display().to_string(),
            message: e.to_string(),
        };
        let tris: Vec<stl_io::Triangle> = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                let n = (b - a).cross(c - a).normalize_or_zero();
                let v = |x: DVec3| stl_io::Vector::new([x.x as f32, x.y as f32, x.z as f32]);
                stl_io::Triangle { normal: v(n), vertices: [v(a), v(b), v(c)] }
            })
            .collect();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
        let result = (|| {
            let mut file = std::fs::File::create(&tmp)?;
            stl_io::write_stl(&mut file, tris.iter())?;
            file.flush()?;
            file.sync_all()?;
            std::fs::rename(&tmp, path)
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        result.map_err(io)
    }
}

/// A fixed irrational offset (in units of `scale`) that keeps sample rays off mesh edges and
/// vertices lying on lattice lines.
fn ray_offset(scale: f64) -> (f64, f64) {
    (scale * 1.234_567_9e-4 * std::f64::consts::SQRT_2, scale * 0.987_654_3e-4 * 3f64.sqrt())
}

/// Where the vertical line through (x, y) crosses the triangle: (z, sign), sign -1 for an
/// upward-facing triangle (leaving an outward-oriented solid going up) and +1 for a downward
/// one; `None` if it misses or the triangle is vertical.
fn crossing([a, b, c]: [DVec3; 3], x: f64, y: f64) -> Option<(f64, i32)> {
    let area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    if area == 0.0 {
        return None;
    }
    let w0 = ((b.x - x) * (c.y - y) - (c.x - x) * (b.y - y)) / area;
    let w1 = ((c.x - x) * (a.y - y) - (a.x - x) * (c.y - y)) / area;
    let w2 = 1.0 - w0 - w1;
    if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
        return None;
    }
    Some((w0 * a.z + w1 * b.z + w2 * c.z, if area > 0.0 { -1 } else { 1 }))
}

/// Wall particles inside closed meshes: the points `origin + (i + 1/2) d` of the cubic lattice
/// of spacing `d` (m) that lie inside a mesh and have a point outside it within `layers`
/// lattice steps (so the solid is filled to about `layers d` below its surface, enough for a
/// kernel support of `2h <= layers d`; deeper points are not needed). Returns the positions and
/// the index of the mesh each belongs to (the first mesh, for a point inside two).
///
/// Errors: [`GeometryError::SpacingNotPositive`], [`GeometryError::NoLayers`],
/// [`GeometryError::Empty`] (a mesh without triangles), [`GeometryError::MeshOpen`] (a mesh
/// with holes or inconsistent orientation: its inside is undefined),
/// [`GeometryError::TooManyParticles`] (a mesh spanning more than [`MAX_SAMPLE_POINTS`]
/// lattice points).
pub fn sample_meshes(
    meshes: &[TriMesh],
    d: f64,
    layers: usize,
    origin: DVec3,
) -> Result<(Vec<DVec3>, Vec<u32>), GeometryError> {
    if !(d.is_finite() && d > 0.0) {
        return Err(GeometryError::SpacingNotPositive { spacing: d });
    }
    if layers == 0 {
        return Err(GeometryError::NoLayers);
    }
    if !origin.is_finite() {
        return Err(GeometryError::NonFinitePosition { index: 0 });
    }
    let mut points: Vec<(DVec3, u32)> = Vec::new();
    for (label, mesh) in meshes.iter().enumerate() {
        let (lo, hi) = mesh.bounds().ok_or(GeometryError::Empty)?;
        let open = mesh.open_edges();
        if open > 0 {
            return Err(GeometryError::MeshOpen { mesh: label, edges: open });
        }
        // Lattice index range covering the mesh plus one point outside on every side.
        let first = ((lo - origin) / d - 0.5).floor() - 1.0;
        let last = ((hi - origin) / d - 0.5).ceil() + 1.0;
        let n = (last - first + 1.0).max(DVec3::ONE);
        let count = n.x * n.y * n.z;
        if count > MAX_SAMPLE_POINTS as f64 {
            return Err(GeometryError::TooManyParticles { count, limit: MAX_SAMPLE_POINTS });
        }
        let (nx, ny, nz) = (n.x as usize, n.y as usize, n.z as usize);
        let at = |i: usize, j: usize, k: usize| {
            origin + (first + DVec3::new(i as f64, j as f64, k as f64) + 0.5) * d
        };
        // Crossings per column, from each triangle's footprint.
        let (ox, oy) = ray_offset(d);
        let mut columns: Vec<Vec<(f64, i32)>> = vec![Vec::new(); nx * ny];
        for t in &mesh.triangles {
            let tri = t.map(|i| mesh.vertices[i as usize]);
            let tlo = tri[0].min(tri[1]).min(tri[2]);
            let thi = tri[0].max(tri[1]).max(tri[2]);
            let i0 = (((tlo.x - origin.x) / d - 0.5 - first.x).floor().max(0.0)) as usize;
            let i1 = (((thi.x - origin.x) / d - 0.5 - first.x).ceil() as usize).min(nx - 1);
            let j0 = (((tlo.y - origin.y) / d - 0.5 - first.y).floor().max(0.0)) as usize;
            let j1 = (((thi.y - origin.y) / d - 0.5 - first.y).ceil() as usize).min(ny - 1);
            for i in i0..=i1 {
                for j in j0..=j1 {
                    let x = at(i, j, 0);
                    if let Some(c) = crossing(tri, x.x + ox, x.y + oy) {
                        columns[i * ny + j].push(c);
                    }
                }
            }
        }
        let mut inside = vec![false; nx * ny * nz];
        for (col, crossings) in columns.iter_mut().enumerate() {
            crossings.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (mut w, mut next) = (0, 0);
            for k in 0..nz {
                let z = origin.z + (first.z + k as f64 + 0.5) * d;
                while next < crossings.len() && crossings[next].0 < z {
                    w += crossings[next].1;
                    next += 1;
                }
                inside[col * nz + k] = w != 0;
            }
        }
        for [i, j, k] in shell(&inside, [nx, ny, nz], layers) {
            points.push((at(i, j, k), label as u32));
        }
    }
    // One particle per lattice point: the first mesh keeps it.
    points.sort_by(|a, b| {
        a.0.x
            .total_cmp(&b.0.x)
            .then(a.0.y.total_cmp(&b.0.y))
            .then(a.0.z.total_cmp(&b.0.z))
            .then(a.1.cmp(&b.1))
    });
    points.dedup_by(|a, b| a.0 == b.0);
    Ok(points.into_iter().unzip())
}

/// The inside points of the `n[0] x n[1] x n[2]` lattice (`inside` in x-major, then y, then z
/// order) that have an outside point within `layers` lattice steps (points past the grid count
/// as outside).
fn shell(inside: &[bool], n: [usize; 3], layers: usize) -> Vec<[usize; 3]> {
    let [nx, ny, nz] = n;
    let r = layers as i64;
    let mut offsets: Vec<(i64, i64, i64)> = Vec::new();
    for a in -r..=r {
        for b in -r..=r {
            for c in -r..=r {
                if a * a + b * b + c * c <= r * r && (a, b, c) != (0, 0, 0) {
                    offsets.push((a, b, c));
                }
            }
        }
    }
    offsets.sort_by_key(|&(a, b, c)| a * a + b * b + c * c);
    let outside = |i: i64, j: i64, k: i64| {
        i < 0
            || j < 0
            || k < 0
            || i >= nx as i64
            || j >= ny as i64
            || k >= nz as i64
            || !inside[(i as usize * ny + j as usize) * nz + k as usize]
    };
    let mut out = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                if !inside[(i * ny + j) * nz + k] {
                    continue;
                }
                let (a, b, c) = (i as i64, j as i64, k as i64);
                if offsets.iter().any(|&(p, q, s)| outside(a + p, b + q, c + s)) {
                    out.push([i, j, k]);
                }
            }
        }
    }
    out
}
