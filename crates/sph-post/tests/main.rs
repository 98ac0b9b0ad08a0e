//! Every post-processing function on hand-made particle sets with known answers.

use sph_core::glam::{DVec2, DVec3};
use sph_core::{D2, D3, Periodicity};
use sph_post::{
    PostError, StaticClassifier, coincidence, convex_hull_area, droplets, fit_through_origin, holdup,
    log_histogram, modified_capillary_number, ohgusu_static_holdup, piece_contacts, projected_areas,
    vertical_profile,
};

/// A square block of `n x n` particles at spacing `d` with lower-left corner `origin`.
fn block(origin: DVec2, n: usize, d: f64) -> Vec<DVec2> {
    (0..n * n).map(|k| origin + DVec2::new((k % n) as f64 * d, (k / n) as f64 * d)).collect()
}

#[test]
fn two_separate_clusters_are_two_droplets_of_known_volume() {
    let d = 1e-3;
    let mut pos = block(DVec2::ZERO, 4, d); // 16 particles
    pos.extend(block(DVec2::new(0.02, 0.0), 3, d)); // 9 particles, 17 d away
    pos.push(DVec2::new(0.05, 0.05)); // an isolated particle
    let vol: Vec<f64> = (0..pos.len()).map(|k| if k < 16 { 1e-6 } else { 2e-6 }).collect();
    let drops = droplets::<D2<f64>>(&pos, &vol, 2.3 * d, &Periodicity::none()).unwrap();
    assert_eq!(drops.droplets.len(), 3);
    // Largest first: 9 x 2e-6 = 1.8e-5, 16 x 1e-6 = 1.6e-5, 2e-6.
    let v: Vec<f64> = drops.droplets.iter().map(|x| x.volume).collect();
    assert!(
        (v[0] - 1.8e-5).abs() < 1e-18 && (v[1] - 1.6e-5).abs() < 1e-18 && (v[2] - 2e-6).abs() < 1e-18,
        "{v:?}"
    );
    assert_eq!(drops.droplets.iter().map(|x| x.particles).collect::<Vec<_>>(), vec![9, 16, 1]);
    // Every droplet's volume is the sum of its particles' volumes.
    for (k, dr) in drops.droplets.iter().enumerate() {
        let sum: f64 = vol.iter().zip(&drops.label).filter(|(_, l)| **l as usize == k).map(|(v, _)| v).sum();
        assert!((sum - dr.volume).abs() < 1e-18);
    }
    // The 4x4 block's centroid is at 1.5 d.
    assert!((drops.droplets[1].centroid[0] - 1.5e-3).abs() < 1e-15);
    // A link shorter than the spacing splits every particle apart.
    let apart = droplets::<D2<f64>>(&pos, &vol, 0.9 * d, &Periodicity::none()).unwrap();
    assert_eq!(apart.droplets.len(), pos.len());
}

#[test]
fn a_periodic_axis_joins_clusters_across_the_boundary() {
    let d = 1e-3;
    let pos = vec![DVec3::new(0.0005, 0.0, 0.0), DVec3::new(0.0095, 0.0, 0.0)];
    let vol = vec![1.0, 1.0];
    let per =
        Periodicity::<D3<f64>>::new(DVec3::ZERO, DVec3::new(0.01, 1.0, 1.0), [true, false, false]).unwrap();
    assert_eq!(droplets::<D3<f64>>(&pos, &vol, 2.0 * d, &per).unwrap().droplets.len(), 1);
    assert_eq!(droplets::<D3<f64>>(&pos, &vol, 2.0 * d, &Periodicity::none()).unwrap().droplets.len(), 2);
}

#[test]
fn a_known_profile_integrates_to_the_volume_inside() {
    // 10 particles per row, rows at y = 0.5, 1.5, ... 4.5 mm, row k with volume (k + 1).
    let mut pos = Vec::new();
    let mut vol = Vec::new();
    for k in 0..5 {
        for i in 0..10 {
            pos.push(DVec2::new(i as f64 * 1e-3, (k as f64 + 0.5) * 1e-3));
            vol.push((k + 1) as f64);
        }
    }
    let p = vertical_profile::<D2<f64>>(&pos, &vol, 1, 0.0, 2e-3, 2).unwrap();
    // Slab [0, 2) mm holds rows 0, 1 (10 + 20); [2, 4) rows 2, 3 (30 + 40); row 4 is outside.
    assert_eq!(p, vec![30.0, 70.0]);
    let all = vertical_profile::<D2<f64>>(&pos, &vol, 1, 0.0, 1e-3, 5).unwrap();
    assert_eq!(all.iter().sum::<f64>(), vol.iter().sum::<f64>());
    assert_eq!(vertical_profile::<D2<f64>>(&pos, &vol, 1, 0.0, 1e-3, 0), Err(PostError::NoBins));
    assert!(matches!(
        vertical_profile::<D2<f64>>(&pos, &vol[1..], 1, 0.0, 1e-3, 5),
        Err(PostError::LengthMismatch { .. })
    ));
}

#[test]
fn static_classification_needs_the_whole_window() {
    let mut c = StaticClassifier::new(1e-3, 0.05).unwrap();
    let slow = DVec2::new(5e-4, 0.0);
    let fast = DVec2::new(0.0, 0.1);
    c.update::<D2<f64>>(0.0, &[slow, fast]);
    c.update::<D2<f64>>(0.03, &[slow, fast]);
    assert_eq!(c.is_static(), vec![false, false]); // 0.03 s < window
    c.update::<D2<f64>>(0.06, &[slow, slow]);
    // Particle 0 slow since t = 0 (0.06 s >= 0.05 s); particle 1 moved at 0.03 s.
    assert_eq!(c.is_static(), vec![true, false]);
    c.update::<D2<f64>>(0.09, &[fast, slow]);
    assert_eq!(c.is_static(), vec![false, true]);
    assert!(StaticClassifier::new(0.0, 0.05).is_err());
    // Removing particle 0 keeps particle 1's record (still static at 0.12).
    c.retain(&[false, true]);
    c.update::<D2<f64>>(0.12, &[slow]);
    assert_eq!(c.is_static(), vec![true]);
}

#[test]
fn holdup_fractions_split_total_into_static_and_dynamic() {
    let vol = [1.0, 2.0, 3.0, 4.0];
    let in_bed = [true, true, true, false];
    let st = [true, false, true, true];
    let h = holdup(&vol, &in_bed, &st, 10.0).unwrap();
    assert_eq!((h.total, h.static_), (0.6, 0.4));
    assert!((h.dynamic - 0.2).abs() < 1e-15);
    assert!(h.total >= 0.0 && h.total <= 1.0);
    assert!(matches!(holdup(&vol, &in_bed, &st, 0.0), Err(PostError::NotPositive { .. })));
}

#[test]
fn a_known_coincidence() {
    // Reference holdup at x = 0 and 10 mm; the other run has particles at 0.5 mm (coincident),
    // 10.4 mm (coincident) and 5 mm (off site), radius 1 mm.
    let reference = [DVec2::ZERO, DVec2::new(0.01, 0.0)];
    let other = [DVec2::new(0.0005, 0.0), DVec2::new(0.0104, 0.0), DVec2::new(0.005, 0.0)];
    let ov = [1.0, 2.0, 4.0];
    let c = coincidence::<D2<f64>>(&reference, 4.0, &other, &ov, 1e-3, &Periodicity::none()).unwrap();
    assert_eq!((c.site, c.off), (0.75, 1.0));
    // Identical runs coincide fully.
    let same =
        coincidence::<D2<f64>>(&reference, 2.0, &reference, &[1.0, 1.0], 1e-3, &Periodicity::none()).unwrap();
    assert_eq!((same.site, same.off), (1.0, 0.0));
}

#[test]
fn histogram_fit_and_hull_on_known_data() {
    let h = log_histogram(&[1.5, 2.0, 15.0, 150.0, 1000.0, 0.5], 1.0, 1000.0, 3).unwrap();
    assert_eq!(h.iter().map(|b| b.count).collect::<Vec<_>>(), vec![2, 1, 1]);
    assert!((h[1].lo - 10.0).abs() < 1e-9 && (h[2].hi - 1000.0).abs() < 1e-9);
    assert!(log_histogram(&[1.0], 2.0, 1.0, 3).is_err());
    assert_eq!(fit_through_origin(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]), Some(2.0));
    assert_eq!(fit_through_origin(&[0.0], &[1.0]), None);
    // Unit square with interior and duplicate points: area 1; a triangle 0.5; a line 0.
    let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5], [1.0, 1.0]];
    assert!((convex_hull_area(&sq) - 1.0).abs() < 1e-15);
    assert!((convex_hull_area(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]) - 0.5).abs() < 1e-15);
    assert_eq!(convex_hull_area(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), 0.0);
}

#[test]
fn ohgusu_examples_of_physics_md() {
    // phi 0.7, eps 0.45, D_p 24 mm, theta 120: Cp = 19.3, h_s = 0.168; phi 0.8, eps 0.5,
    // D_p 40 mm, theta 150: Cp = 60.3, h_s = 0.035 (slag: 2600 kg/m^3, 0.5 N/m).
    let cp1 = modified_capillary_number(2600.0, 9.81, 0.7, 0.45, 0.024, 0.5, 120.0);
    let cp2 = modified_capillary_number(2600.0, 9.81, 0.8, 0.5, 0.040, 0.5, 150.0);
    assert!((cp1 - 19.3).abs() < 0.05, "{cp1}");
    assert!((cp2 - 60.3).abs() < 0.05, "{cp2}");
    assert!((ohgusu_static_holdup(cp1) - 0.168).abs() < 5e-4);
    assert!((ohgusu_static_holdup(cp2) - 0.035).abs() < 5e-4);
}

#[test]
fn bad_droplet_input_is_refused() {
    let pos = [DVec2::ZERO, DVec2::new(f64::NAN, 0.0)];
    assert_eq!(
        droplets::<D2<f64>>(&pos, &[1.0, 1.0], 1.0, &Periodicity::none()),
        Err(PostError::NotFinite { what: "position", index: 1 })
    );
    assert!(matches!(
        droplets::<D2<f64>>(&pos[..1], &[1.0], -1.0, &Periodicity::none()),
        Err(PostError::NotPositive { .. })
    ));
    assert!(droplets::<D2<f64>>(&[], &[], 1.0, &Periodicity::none()).unwrap().droplets.is_empty());
}

mod output {
    use sph_post::output::{Field, OutputError, write_csv, write_text, write_vtu};

    fn dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("sph-post-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_vtu_file_holds_the_points_and_fields() {
        let d = dir("vtu");
        let path = d.join("fluid.vtu");
        let pts = [[0.0, 0.0, 0.0], [1e-3, 0.0, 0.0], [0.0, 2e-3, 0.5]];
        let p = [1.0, 2.0, 3.5];
        let v = [[0.1, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.3]];
        let id = [0u32, 0, 7];
        write_vtu(
            &path,
            &pts,
            &[
                Field::Scalar("pressure_Pa", &p),
                Field::Vector("velocity_m_s", &v),
                Field::Label("droplet", &id),
            ],
        )
        .unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("UnstructuredGrid") && text.contains("NumberOfPoints=\"3\""), "{text}");
        for name in ["pressure_Pa", "velocity_m_s", "droplet"] {
            assert!(text.contains(name), "missing {name}");
        }
        // It parses back with the same point count.
        let back = vtkio::Vtk::import(&path).unwrap();
        if let vtkio::model::DataSet::UnstructuredGrid { pieces, .. } = back.data {
            let vtkio::model::Piece::Inline(piece) = &pieces[0] else { panic!("not inline") };
            assert_eq!(piece.num_points(), 3);
            let vtkio::model::Attribute::DataArray(a) = &piece.data.point[0] else {
                panic!("not a data array")
            };
            assert_eq!(a.data.clone().into_vec::<f64>().unwrap(), p.to_vec());
        } else {
            panic!("not an unstructured grid");
        }
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn a_nan_is_refused_and_the_previous_file_survives() {
        let d = dir("nan");
        let path = d.join("fluid.vtu");
        let pts = [[0.0, 0.0, 0.0]];
        write_vtu(&path, &pts, &[Field::Scalar("p", &[1.0])]).unwrap();
        let before = std::fs::read(&path).unwrap();
        let e = write_vtu(&path, &pts, &[Field::Scalar("p", &[f64::NAN])]).unwrap_err();
        assert!(matches!(e, OutputError::NotFinite { index: 0, .. }), "{e}");
        assert_eq!(std::fs::read(&path).unwrap(), before);
        let e = write_vtu(&path, &pts, &[Field::Scalar("p", &[1.0, 2.0])]).unwrap_err();
        assert!(matches!(e, OutputError::LengthMismatch { got: 2, expected: 1, .. }));
        // No temporary file is left behind.
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn csv_and_text_round_trip() {
        let d = dir("csv");
        let path = d.join("profile.csv");
        write_csv(&path, &["z_m", "volume_m3"], &[vec![0.0, 1e-6], vec![0.005, 2.5e-6]]).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "z_m,volume_m3\n0,0.000001\n0.005,0.0000025\n");
        assert!(matches!(
            write_csv(&path, &["a"], &[vec![1.0, 2.0]]),
            Err(OutputError::LengthMismatch { .. })
        ));
        assert!(matches!(
            write_csv(&path, &["a"], &[vec![f64::INFINITY]]),
            Err(OutputError::NotFinite { .. })
        ));
        // A folder that does not exist is an I/O error naming the path.
        let e = write_text(&d.join("missing").join("x.json"), "{}").unwrap_err();
        assert!(e.to_string().contains("missing"), "{e}");
        std::fs::remove_dir_all(&d).ok();
    }
}

/// A cube of lattice points of side `n d` at `origin`.
fn cube(origin: DVec3, n: usize, d: f64) -> Vec<DVec3> {
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                out.push(origin + DVec3::new(i as f64, j as f64, k as f64) * d);
            }
        }
    }
    out
}

#[test]
fn droplets_touching_pieces_are_counted_once_per_piece() {
    let d = 1e-3;
    // Two solid pieces: cubes of 4 d at x = 0 and x = 10 d.
    let mut solid = cube(DVec3::ZERO, 4, d);
    let mut piece = vec![0u32; solid.len()];
    solid.extend(cube(DVec3::new(10.0 * d, 0.0, 0.0), 4, d));
    piece.resize(solid.len(), 1);
    // Droplet A: a line of 6 particles from x = 4 d to 9 d (volume 6 d^3), 1 d from both
    // pieces; droplet B: one particle 2 d above piece 0's top face; droplet C: far away.
    let mut fluid: Vec<DVec3> = (4..10).map(|k| DVec3::new(k as f64, 0.0, 0.0) * d).collect();
    fluid.push(DVec3::new(1.0, 1.0, 5.0) * d);
    fluid.push(DVec3::new(30.0, 30.0, 30.0) * d);
    let vol = vec![d * d * d; fluid.len()];
    let none = Periodicity::<D3<f64>>::none();
    let drops = droplets::<D3<f64>>(&fluid, &vol, 2.3 * d, &none).unwrap();
    assert_eq!(drops.droplets.len(), 3);
    let c = piece_contacts::<D3<f64>>(&drops, &fluid, &solid, &piece, 2, 2.3 * d, &none).unwrap();
    let v = d * d * d;
    assert_eq!(c[0].droplets, 2);
    assert!((c[0].volume - 7.0 * v).abs() < 1e-6 * v, "{}", c[0].volume / v);
    assert_eq!(c[1].droplets, 1);
    assert!((c[1].volume - 6.0 * v).abs() < 1e-6 * v, "{}", c[1].volume / v);
    // A shorter reach (1.5 d) still sees A on both sides but not B (2 d away).
    let c = piece_contacts::<D3<f64>>(&drops, &fluid, &solid, &piece, 2, 1.5 * d, &none).unwrap();
    assert_eq!((c[0].droplets, c[1].droplets), (1, 1));
    // Bad input names the value.
    let bad = piece_contacts::<D3<f64>>(&drops, &fluid, &solid, &piece, 1, 2.3 * d, &none);
    assert!(matches!(bad, Err(PostError::PieceOutOfRange { piece: 1, pieces: 1, .. })), "{bad:?}");
    let bad = piece_contacts::<D3<f64>>(&drops, &fluid[1..], &solid, &piece, 2, 2.3 * d, &none);
    assert!(matches!(bad, Err(PostError::LengthMismatch { .. })), "{bad:?}");
    let bad = piece_contacts::<D3<f64>>(&drops, &fluid, &solid, &piece, 2, -1.0, &none);
    assert!(matches!(bad, Err(PostError::NotPositive { .. })), "{bad:?}");
}

#[test]
fn projected_area_of_a_cube_is_its_face() {
    let d = 1e-3;
    let mut solid = cube(DVec3::ZERO, 4, d);
    let mut piece = vec![0u32; solid.len()];
    // A 2 x 5 x 3 block: its projection on the x-y plane is (1 d) x (4 d).
    for i in 0..2 {
        for j in 0..5 {
            for k in 0..3 {
                solid.push(DVec3::new(20.0 + i as f64, j as f64, k as f64) * d);
                piece.push(1);
            }
        }
    }
    let a = projected_areas::<D3<f64>>(&solid, &piece, 3, 2).unwrap();
    assert!((a[0] - 9.0 * d * d).abs() < 1e-12 * d * d, "{}", a[0] / (d * d));
    assert!((a[1] - 4.0 * d * d).abs() < 1e-12 * d * d, "{}", a[1] / (d * d));
    assert_eq!(a[2], 0.0, "a piece without particles has no area");
    // Projected along x instead: the block's y-z face, 4 d x 2 d.
    let a = projected_areas::<D3<f64>>(&solid, &piece, 2, 0).unwrap();
    assert!((a[1] - 8.0 * d * d).abs() < 1e-12 * d * d);
    assert!(matches!(
        projected_areas::<D3<f64>>(&solid, &piece, 2, 3),
        Err(PostError::BadAxis { axis: 3, dim: 3 })
    ));
}
