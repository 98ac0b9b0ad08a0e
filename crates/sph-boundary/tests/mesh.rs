//! Triangle meshes: the icosphere's volume, STL round trips, bad STL data refused with a typed
//! error, and wall sampling of closed meshes (known counts for a cube, agreement with the
//! bed's own sampling).

use proptest::prelude::*;
use sph_boundary::GeometryError;
use sph_boundary::bed::{BedSpec, generate_bed};
use sph_boundary::mesh::{TriMesh, sample_meshes};
use sph_core::glam::DVec3;

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("sph-boundary-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// An axis-aligned box from `lo` to `hi`, outward triangles.
fn cuboid(lo: DVec3, hi: DVec3) -> TriMesh {
    let v: Vec<DVec3> = (0..8)
        .map(|k| {
            DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect();
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let t = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    TriMesh::new(v, t).unwrap()
}

#[test]
fn an_icosphere_is_closed_and_encloses_a_sphere_volume() {
    let r = 0.01;
    let m = TriMesh::icosphere(DVec3::new(0.1, 0.2, 0.3), r, 3);
    assert_eq!(m.triangles().len(), 20 * 64);
    assert_eq!(m.open_edges(), 0);
    let exact = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    // An inscribed polyhedron of 1280 faces holds 99.4 % of the sphere.
    assert!((m.volume() / exact - 1.0).abs() < 0.01, "{}", m.volume() / exact);
    assert!(m.contains(DVec3::new(0.1, 0.2, 0.3)));
    assert!(!m.contains(DVec3::new(0.1, 0.2, 0.3 + 1.01 * r)));
    let c = cuboid(DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0));
    assert_eq!(c.open_edges(), 0);
    assert!((c.volume() - 6.0).abs() < 1e-12, "{}", c.volume());
}

#[test]
fn stl_round_trip_keeps_the_mesh_to_f32_precision() {
    let path = tmp("sphere.stl");
    let m = TriMesh::icosphere(DVec3::splat(0.05), 0.02, 2);
    m.write_stl(&path).unwrap();
    let back = TriMesh::read_stl(&path).unwrap();
    assert_eq!(back.triangles().len(), m.triangles().len());
    assert_eq!(back.open_edges(), 0, "shared vertices are merged again");
    assert!((back.volume() / m.volume() - 1.0).abs() < 1e-5);
    // An ASCII file parses too.
    let ascii = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    assert_eq!(TriMesh::from_stl_bytes(ascii).unwrap().triangles().len(), 1);
}

#[test]
fn bad_stl_is_a_typed_error_and_the_old_file_survives() {
    let path = tmp("keep.stl");
    cuboid(DVec3::ZERO, DVec3::ONE).write_stl(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    // Truncated binary data.
    let cut = TriMesh::from_stl_bytes(&bytes[..bytes.len() - 7]);
    assert!(
        matches!(cut, Err(GeometryError::Stl { ref message, .. }) if message.contains("declares 12")),
        "{cut:?}"
    );
    // A declared count far beyond the data is refused before anything is allocated.
    let mut huge = bytes.clone();
    huge[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(TriMesh::from_stl_bytes(&huge), Err(GeometryError::Stl { .. })));
    assert!(matches!(TriMesh::from_stl_bytes(b""), Err(GeometryError::Stl { .. })));
    assert!(matches!(TriMesh::from_stl_bytes(b"solid x\nfacet nonsense\n"), Err(GeometryError::Stl { .. })));
    let missing = TriMesh::read_stl(&tmp("no-such.stl"));
    assert!(
        matches!(missing, Err(GeometryError::Stl { ref file, .. }) if file.contains("no-such.stl")),
        "{missing:?}"
    );
    // A failed write (no such folder) leaves nothing behind; the old file is unchanged.
    assert!(cuboid(DVec3::ZERO, DVec3::ONE).write_stl(&tmp("no/such/dir.stl")).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
    assert!(matches!(
        TriMesh::new(vec![DVec3::ZERO], vec![[0, 0, 1]]),
        Err(GeometryError::MeshIndex { triangle: 0, index: 1, vertices: 1 })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(10_000))]
    /// Random bytes never panic the reader: a mesh or a typed error.
    #[test]
    fn random_bytes_never_panic_the_stl_reader(bytes in proptest::collection::vec(any::<u8>(), 0..400), ascii in any::<bool>()) {
        let mut data = bytes;
        if ascii {
            data.splice(0..0, b"solid r\n".iter().copied());
        }
        match TriMesh::from_stl_bytes(&data) {
            Ok(m) => prop_assert!(m.vertices().iter().all(|v| v.is_finite())),
            Err(e) => {
                let typed = matches!(e, GeometryError::Stl { .. } | GeometryError::NonFinitePosition { .. });
                prop_assert!(typed, "{:?}", e);
            }
        }
    }

    /// Random binary bodies behind a well-formed header (80 bytes, a triangle count that
    /// matches the size, or one that does not): the parser past the size check is reached,
    /// and random floats (NaN, infinite, huge) give a mesh or a typed error, never a panic.
    #[test]
    fn random_binary_bodies_never_panic_the_stl_reader(
        count in 0u32..8,
        body in proptest::collection::vec(any::<u8>(), 0..400),
        exact in any::<bool>(),
    ) {
        let mut data = vec![b'x'; 80];
        data.extend_from_slice(&count.to_le_bytes());
        let mut body = body;
        if exact {
            body.resize(50 * count as usize, 0);
        }
        data.extend_from_slice(&body);
        match TriMesh::from_stl_bytes(&data) {
            Ok(m) => prop_assert!(m.vertices().iter().all(|v| v.is_finite())),
            Err(e) => {
                let typed = matches!(
                    e,
                    GeometryError::Stl { .. } | GeometryError::NonFinitePosition { .. } | GeometryError::MeshIndex { .. }
                );
                prop_assert!(typed, "{:?}", e);
            }
        }
    }
}

#[test]
fn a_cube_is_sampled_to_its_known_shell() {
    let d = 1e-3;
    // A cube of 10 d on the lattice whose points sit at (i + 1/2) d: 10^3 points inside; the
    // 2-layer shell leaves out the 6^3 core.
    let cube = cuboid(DVec3::ZERO, DVec3::splat(10.0 * d));
    let (pts, label) = sample_meshes(std::slice::from_ref(&cube), d, 2, DVec3::ZERO).unwrap();
    assert_eq!(pts.len(), 1000 - 216);
    assert!(label.iter().all(|&l| l == 0));
    assert!(pts.iter().all(|x| x.min_element() > 0.0 && x.max_element() < 10.0 * d));
    // The opposite orientation samples the same points.
    let flipped =
        TriMesh::new(cube.vertices().to_vec(), cube.triangles().iter().map(|t| [t[0], t[2], t[1]]).collect())
            .unwrap();
    assert_eq!(sample_meshes(&[flipped], d, 2, DVec3::ZERO).unwrap().0, pts);
    // A second, overlapping cube: shared points are labelled with the first mesh.
    let other = cuboid(DVec3::splat(5.0 * d), DVec3::splat(15.0 * d));
    let (both, lbl) =
        sample_meshes(&[cuboid(DVec3::ZERO, DVec3::splat(10.0 * d)), other], d, 2, DVec3::ZERO).unwrap();
    assert!(lbl.contains(&1) && both.len() > pts.len());
    let mut sorted = both.clone();
    sorted.dedup();
    assert_eq!(sorted.len(), both.len(), "one particle per lattice point");
    // A mesh with a hole is refused.
    let mut holed = cuboid(DVec3::ZERO, DVec3::ONE);
    let t = holed.triangles()[..11].to_vec();
    holed = TriMesh::new(holed.vertices().to_vec(), t).unwrap();
    assert!(matches!(
        sample_meshes(&[holed], d, 2, DVec3::ZERO),
        Err(GeometryError::MeshOpen { mesh: 0, edges: 3 })
    ));
    assert!(matches!(
        sample_meshes(std::slice::from_ref(&cube), 0.0, 2, DVec3::ZERO),
        Err(GeometryError::SpacingNotPositive { .. })
    ));
    assert!(matches!(sample_meshes(&[cube], d, 0, DVec3::ZERO), Err(GeometryError::NoLayers)));
}

#[test]
fn a_bed_exported_to_stl_and_sampled_back_matches_its_own_sampling() {
    let bed = generate_bed(&BedSpec {
        hi: DVec3::splat(0.03),
        shapes: 2,
        copies: 2,
        size: 0.01,
        seed: 3,
        max_steps: 5000,
        ..BedSpec::default()
    })
    .unwrap();
    let path = tmp("bed.stl");
    bed.to_mesh(3).write_stl(&path).unwrap();
    let mesh = TriMesh::read_stl(&path).unwrap();
    assert_eq!(mesh.open_edges(), 0);
    let d = 1e-3;
    let direct = bed.wall_particles(d, 3, DVec3::ZERO);
    let (from_stl, _) = sample_meshes(&[mesh], d, 3, DVec3::ZERO).unwrap();
    let from_stl: Vec<DVec3> =
        from_stl.into_iter().filter(|x| (0..3).all(|a| x[a] > bed.lo[a] && x[a] < bed.hi[a])).collect();
    // The faceted spheres lie inside the exact ones (at most 0.3 % of the radius at 3
    // subdivisions), so the STL bed holds slightly fewer particles; the depth criterion
    // differs by under a lattice step.
    let ratio = from_stl.len() as f64 / direct.len() as f64;
    eprintln!("bed sampling: {} from STL, {} direct", from_stl.len(), direct.len());
    assert!((ratio - 1.0).abs() < 0.05, "{} from STL vs {} direct", from_stl.len(), direct.len());
    // Nearly every STL particle is one the bed itself places.
    let set: std::collections::HashSet<[u64; 3]> =
        direct.iter().map(|x| x.to_array().map(f64::to_bits)).collect();
    let common = from_stl.iter().filter(|x| set.contains(&x.to_array().map(f64::to_bits))).count();
    assert!(common as f64 > 0.9 * from_stl.len() as f64, "{common} of {}", from_stl.len());
}
