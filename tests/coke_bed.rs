//! The coke-bed pipeline end to end at a tiny size: the summary's invariants hold.

use sph_examples::coke_bed::{Config, run};

#[test]
fn a_tiny_coke_bed_run_keeps_its_books() {
    let out = std::env::temp_dir().join(format!("sph-coke-bed-{}", std::process::id()));
    // 0.03 m box, d = 3 mm, 8 pieces of 10 mm, 0.03 s: the whole pipeline in seconds.
    let cfg = Config {
        box_size: 0.03,
        spacing: 3e-3,
        piece_size: 0.01,
        shapes: 2,
        copies: 4,
        layer: 0.006,
        end_time: 0.03,
        output_every: 0.01,
        out: out.clone(),
        ..Config::default()
    };
    let mut outputs = 0;
    let s = run(&cfg, |_| outputs += 1).unwrap();
    assert!(outputs >= 3, "{outputs} outputs");
    // Liquid mass is conserved up to the outflow, exactly (particle masses are constant).
    assert!((s.mass_final + s.mass_drained - s.mass_initial).abs() <= 1e-12 * s.mass_initial);
    // Holdup fractions lie in [0, 1] and split into static and dynamic.
    let (t, st, dy) = s.holdup;
    assert!((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&st) && st <= t + 1e-15);
    assert!((t - st - dy).abs() < 1e-12);
    // Every droplet's volume is a sum of particle volumes: together they are the liquid volume.
    let drops: f64 = s.droplets.iter().sum();
    assert!((drops - s.volume.1).abs() <= 1e-9 * s.volume.1, "{drops} vs {}", s.volume.1);
    // The last vertical profile integrates to the liquid volume in the box.
    assert!(
        (s.profile_volume - s.volume.1).abs() <= 1e-9 * s.volume.1,
        "{} vs {}",
        s.profile_volume,
        s.volume.1
    );
    // Weak compressibility: the volume changed by less than 2 % (nothing drained this early).
    assert!(((s.volume.1 - s.volume.0) / s.volume.0).abs() < 0.02);
    // Fig. 9: one row per piece, areas positive and below the box cross-section, and no piece
    // touches more holdup volume than the bed holds.
    assert_eq!(s.pieces.len(), cfg.shapes * cfg.copies);
    let held: f64 = s.held.iter().map(|h| h.1).sum();
    for &(area, n, v) in &s.pieces {
        assert!(area > 0.0 && area < cfg.box_size * cfg.box_size, "area {area}");
        assert!(v <= held * (1.0 + 1e-12) && (n == 0) == (v == 0.0), "{n} droplets, {v} m^3 of {held}");
    }
    // A looser speed threshold classifies at least as much liquid as static.
    let hs: Vec<f64> = s.static_sensitivity.iter().map(|r| r.1).collect();
    assert_eq!(hs.len(), 3);
    assert!(hs.windows(2).all(|w| w[0] <= w[1] + 1e-15), "{hs:?}");
    assert!((hs[0] - st).abs() < 1e-15, "the default threshold's row is the summary's static holdup");
    // The files exist.
    for f in [
        "summary.json",
        "summary.txt",
        "holdup.csv",
        "profiles.csv",
        "droplet_histogram.csv",
        "pieces.csv",
        "bed.vtu",
        "bed.stl",
        "fluid_0000.vtu",
        "holdup.png",
        "profiles.png",
        "static_profiles.png",
        "droplet_histogram.png",
        "fig9_pieces.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let json = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(json.contains("\"holdup_static\""), "{json}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["holdup_static"].as_f64(), Some(st));
    assert_eq!(v["state_hash"].as_str(), Some(format!("{:016x}", s.state_hash).as_str()));
    // The run is deterministic: the same configuration gives the same final state, bit for bit.
    let again = run(&Config { out: out.join("again"), vtu: false, ..cfg.clone() }, |_| {}).unwrap();
    assert_eq!(again.state_hash, s.state_hash);
    std::fs::remove_dir_all(&out).ok();
}
