//! The funnel case: the column analysis on hand-made particle sets with known answers, and a
//! tiny run of the whole pipeline.

use sph_examples::funnel::{FunnelConfig, column, run_funnel};
use sph_sim::glam::DVec3;

#[test]
fn an_attached_column_and_a_broken_off_drop_are_told_apart() {
    let d = 1e-3;
    // A column from z = 2 d (in the funnel) down to z = -5 d, a 4-particle drop at -10 d..-13 d,
    // and one spray particle at -20 d.
    let mut pos: Vec<DVec3> = (-5..=2).map(|k| DVec3::new(0.0, 0.0, k as f64 * d)).collect();
    pos.extend((10..14).map(|k| DVec3::new(0.0, 0.0, -(k as f64) * d)));
    pos.push(DVec3::new(0.0, 0.0, -20.0 * d));
    let vol = vec![d * d * d; pos.len()];
    let c = column(&pos, &vol, 2.3 * d, 3, 0.5, 0.0).unwrap();
    assert!((c.attached_length - 5.0 * d).abs() < 1e-15, "{}", c.attached_length);
    assert_eq!(c.drops, 1, "the single spray particle is not a drop");
    assert_eq!(c.break_z, Some(-5.0 * d));
    assert!((c.funnel_volume - 2.0 * d * d * d).abs() < 1e-20, "two particles above the outlet");
    // Without the drop the column is continuous.
    let c = column(&pos[..8], &vol[..8], 2.3 * d, 3, 0.5, 0.0).unwrap();
    assert_eq!((c.drops, c.break_z), (0, None));
}

#[test]
fn a_tiny_funnel_run_conserves_its_liquid() {
    let out = std::env::temp_dir().join(format!("sph-funnel-{}", std::process::id()));
    let cfg = FunnelConfig {
        spacing: 3e-3,
        fill_height: 0.02,
        end_time: 0.05,
        out: out.clone(),
        ..FunnelConfig::default()
    };
    let s = run_funnel(&cfg, |_| {}).unwrap();
    assert!(s.history.len() >= 5);
    let v0 = s.history[0].funnel_volume;
    for c in &s.history {
        assert!(c.attached_length >= 0.0);
        assert_eq!(c.break_z.is_some(), c.drops > 0);
        // Liquid leaves the funnel; it never gains any.
        assert!(c.funnel_volume <= v0 * 1.02, "{} vs {v0}", c.funnel_volume);
        // Funnel + stream + drained is the liquid volume, up to weak compressibility (2 %).
        let total = c.funnel_volume + c.stream_volume + c.drained_volume;
        assert!((total / v0 - 1.0).abs() < 0.02, "t = {}: {total} vs {v0}", c.time);
    }
    for f in ["column.csv", "column.png", "summary.json"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let bad = run_funnel(&FunnelConfig { solid_fraction: 0.3, out: out.clone(), ..cfg.clone() }, |_| {});
    assert!(bad.unwrap_err().to_string().contains("solid fraction 0.3"));
    let bad = run_funnel(&FunnelConfig { fill_height: 0.1, out: out.clone(), ..cfg }, |_| {});
    assert!(bad.unwrap_err().to_string().contains("fill height 0.1"));
    std::fs::remove_dir_all(&out).ok();
}
