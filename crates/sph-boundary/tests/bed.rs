//! Packed-bed generation: settled pieces rest on each other without interpenetrating, the bed
//! is reproducible from its seed, and its porosity lies in the range of random packings.

use sph_boundary::bed::{BedSpec, generate_bed};
use sph_core::glam::DVec3;

fn small(seed: u64) -> BedSpec {
    BedSpec {
        hi: DVec3::splat(0.04),
        shapes: 3,
        copies: 12,
        size: 0.01,
        seed,
        max_steps: 40_000,
        ..BedSpec::default()
    }
}

#[test]
fn a_small_bed_settles_without_interpenetration() {
    let bed = generate_bed(&small(7)).unwrap();
    let r = bed.report;
    eprintln!("{r:?}");
    assert_eq!(bed.pieces.len(), 36);
    // Every piece inside the box, resting below its top.
    for p in &bed.pieces {
        for (c, rad) in p.world_spheres() {
            for a in 0..3 {
                assert!(c[a] + 0.05 * rad > bed.lo[a], "piece below the box: {c}");
            }
            assert!(c.x - 0.05 * rad < bed.hi.x && c.y - 0.05 * rad < bed.hi.y);
        }
    }
    // Settled: slow, overlaps below 2 % of the size.
    assert!(r.final_speed < 1e-2, "still moving at {} m/s", r.final_speed);
    assert!(r.max_overlap < 0.02 * 0.01, "overlap {} m", r.max_overlap);
    // Random packings of irregular pieces: void fraction 0.35-0.6 (the paper's bed ~0.45).
    assert!(r.porosity > 0.35 && r.porosity < 0.6, "porosity {}", r.porosity);
    assert!(r.sphericity > 0.6 && r.sphericity <= 1.0, "sphericity {}", r.sphericity);
    assert!((r.equivalent_diameter / 0.01 - 1.0).abs() < 0.25, "d_eq {}", r.equivalent_diameter);
}

#[test]
fn the_bed_is_reproducible_from_its_seed() {
    let tiny = |seed| BedSpec { copies: 3, max_steps: 3000, ..small(seed) };
    let (a, b, c) =
        (generate_bed(&tiny(3)).unwrap(), generate_bed(&tiny(3)).unwrap(), generate_bed(&tiny(4)).unwrap());
    assert_eq!(a, b);
    assert_ne!(a.pieces, c.pieces);
}
