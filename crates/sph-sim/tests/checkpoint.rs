//! Checkpoint and restart: a split run continues bit for bit; bad checkpoints are refused with
//! a typed error and change nothing; an interrupted write leaves the previous file readable.

use proptest::prelude::*;
use sph_sim::boundary::WallSet;
use sph_sim::boundary::sample::{Faces, box_walls};
use sph_sim::checkpoint::{CHECKPOINT_VERSION, CheckpointError};
use sph_sim::core::lattice;
use sph_sim::glam::DVec2;
use sph_sim::rheology::Cross;
use sph_sim::{DensityMode, Simulation, SimulationBuilder, TimeScheme};

use super::{D, S};

type Sim = Simulation<S, sph_sim::kernels::WendlandC4<S>, sph_sim::eos::Tait<f64>, (), Cross<f64>>;

/// A 10 x 10 block collapsing in a 0.3 m wide tank: Cross rheology (shear-rate and viscosity
/// fields), MLS re-initialisation every 10 steps.
fn collapse() -> Sim {
    collapse_with(TimeScheme::KickDriftKick)
}

/// [`collapse`] under `scheme`.
fn collapse_with(scheme: TimeScheme) -> Sim {
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [10, 10, 1], D);
    let walls = box_walls::<S>(DVec2::ZERO, DVec2::new(0.3, 0.2), D, 3, Faces::open_top::<S>()).unwrap();
    SimulationBuilder::<S>::new(D)
        .reference_density(1000.0)
        .sound_speed(15.0)
        .rheology(Cross::bingham(0.01, 0.5).unwrap())
        .gravity(DVec2::new(0.0, -9.81))
        .density_mode(DensityMode::Continuity { reinit_every: 10 })
        .time_scheme(scheme)
        .fluid_positions(&fluid)
        .wall(WallSet::new(walls).unwrap())
        .build()
        .unwrap()
}

/// [`collapse`] after `steps` steps.
fn collapse_after(steps: usize) -> Sim {
    let mut sim = collapse();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("sph-sim-checkpoint-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn a_split_run_continues_bit_for_bit() {
    // The second-order scheme carries the previous step's continuity rate across the split.
    for scheme in [TimeScheme::KickDriftKick, TimeScheme::SecondOrder] {
        split_run(scheme);
    }
}

fn split_run(scheme: TimeScheme) {
    let mut whole = collapse_with(scheme);
    let mut first = collapse_with(scheme);
    for _ in 0..37 {
        whole.step().unwrap();
        first.step().unwrap();
    }
    // Remove some fluid before the checkpoint, as an outflow would: the count changes.
    let cut = |_: usize, x: DVec2| x.x < 0.02 && x.y < 0.02;
    assert!(whole.remove_fluid(cut) > 0);
    first.remove_fluid(cut);
    let path = tmp(&format!("split-{scheme:?}.ckpt"));
    first.save_checkpoint(&path).unwrap();
    drop(first);
    let mut second = collapse_with(scheme);
    second.restore_checkpoint(&path).unwrap();
    assert_eq!(second.state_hash(), whole.state_hash());
    for _ in 37..90 {
        let (a, b) = (whole.step().unwrap(), second.step().unwrap());
        assert_eq!(a.dt.to_bits(), b.dt.to_bits());
    }
    assert_eq!(second.state_hash(), whole.state_hash());
    assert_eq!(second.fluid().pos(), whole.fluid().pos());
    assert_eq!(second.viscosities(), whole.viscosities());
    assert!(whole.fluid().vel().iter().any(|v| v.length() > 0.05), "the block really moved");
}

#[test]
fn bad_checkpoints_are_refused_and_change_nothing() {
    let sim = collapse_after(5);
    let good = sim.checkpoint_bytes();
    let mut target = collapse();
    let before = target.state_hash();
    let refuse = |target: &mut Sim, bytes: &[u8]| target.restore_checkpoint_bytes(bytes).unwrap_err();
    assert!(matches!(refuse(&mut target, b"not a checkpoint"), CheckpointError::BadMagic));
    assert!(matches!(refuse(&mut target, &good[..good.len() / 2]), CheckpointError::Checksum { .. }));
    assert!(matches!(refuse(&mut target, &good[..10]), CheckpointError::Truncated { .. }));
    let mut flipped = good.clone();
    flipped[100] ^= 0x10;
    assert!(matches!(refuse(&mut target, &flipped), CheckpointError::Checksum { .. }));
    let mut version = good.clone();
    version[8..12].copy_from_slice(&(CHECKPOINT_VERSION + 1).to_le_bytes());
    let e = refuse(&mut target, &version);
    assert!(
        matches!(e, CheckpointError::Version { found, expected } if found == CHECKPOINT_VERSION + 1 && expected == CHECKPOINT_VERSION)
    );
    // Another scene: the tank of the other tests has a different wall.
    let mut other = super::tank();
    let e = other.restore_checkpoint_bytes(&good).unwrap_err();
    assert!(matches!(e, CheckpointError::Mismatch { what: "wall particles", .. }), "{e}");
    assert!(e.to_string().contains("wall particles"));
    let missing = target.restore_checkpoint(&tmp("no-such.ckpt")).unwrap_err();
    assert!(matches!(missing, CheckpointError::Io { .. }));
    assert_eq!(target.state_hash(), before, "nothing changed");
    // The good one restores.
    target.restore_checkpoint_bytes(&good).unwrap();
    assert_eq!(target.state_hash(), sim.state_hash());
}

#[test]
fn an_interrupted_write_leaves_the_previous_checkpoint_readable() {
    let mut sim = collapse();
    sim.step().unwrap();
    let path = tmp("keep.ckpt");
    sim.save_checkpoint(&path).unwrap();
    let saved = sim.state_hash();
    for _ in 0..3 {
        sim.step().unwrap();
    }
    assert!(matches!(sim.save_checkpoint_interrupted(&path), Err(CheckpointError::Io { .. })));
    let mut back = collapse();
    back.restore_checkpoint(&path).unwrap();
    assert_eq!(back.state_hash(), saved);
    let leftovers = std::fs::read_dir(path.parent().unwrap())
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().contains(".keep.ckpt.tmp"))
        .count();
    assert_eq!(leftovers, 0, "the temporary file is removed");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(10_000))]
    /// Random bytes, with or without a valid magic, version and checksum around them, never
    /// panic the reader and never change the scene unless accepted.
    #[test]
    fn random_bytes_never_panic_the_checkpoint_reader(body in proptest::collection::vec(any::<u8>(), 0..300), framed in any::<bool>()) {
        let bytes = if framed {
            let mut b = b"SPHCKPT\0".to_vec();
            b.extend_from_slice(&CHECKPOINT_VERSION.to_le_bytes());
            b.extend_from_slice(&body);
            b.extend_from_slice(&sph_sim::core::Fnv1a::hash(&b).to_le_bytes());
            b
        } else {
            body
        };
        thread_local! { static SIM: std::cell::RefCell<Sim> = std::cell::RefCell::new(collapse()); }
        SIM.with(|s| {
            let mut s = s.borrow_mut();
            let before = s.state_hash();
            if s.restore_checkpoint_bytes(&bytes).is_err() {
                assert_eq!(s.state_hash(), before);
            }
        });
    }
}

#[test]
fn an_implicit_viscosity_run_restarts_to_the_solver_tolerance() {
    let implicit = || -> Sim {
        let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [10, 10, 1], D);
        let walls = box_walls::<S>(DVec2::ZERO, DVec2::new(0.3, 0.2), D, 3, Faces::open_top::<S>()).unwrap();
        SimulationBuilder::<S>::new(D)
            .reference_density(1000.0)
            .sound_speed(15.0)
            .rheology(
                Cross::bingham_with(1.0, 5.0, 1000.0, sph_sim::rheology::CrossMapping::Matched).unwrap(),
            )
            .gravity(DVec2::new(0.0, -9.81))
            .viscous_integration(sph_sim::ViscousIntegration::implicit())
            .fluid_positions(&fluid)
            .wall(WallSet::new(walls).unwrap())
            .build()
            .unwrap()
    };
    let (mut whole, mut first) = (implicit(), implicit());
    for _ in 0..40 {
        whole.step().unwrap();
        first.step().unwrap();
    }
    let bytes = first.checkpoint_bytes();
    drop(first);
    let mut second = implicit();
    second.restore_checkpoint_bytes(&bytes).unwrap();
    // The restored viscosities are those the uninterrupted run carries into its next solve.
    assert_eq!(second.viscosities(), whole.viscosities());
    for _ in 0..50 {
        whole.step().unwrap();
        second.step().unwrap();
    }
    let drift = whole
        .fluid()
        .pos()
        .iter()
        .zip(second.fluid().pos())
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    // Measured: 1.2e-12 m.
    assert!(drift < 1e-9 * D, "positions differ by {drift:e} m after the restart");
    assert!(whole.fluid().vel().iter().any(|v| v.length() > 0.01), "the block really moved");
}

/// The byte offset of the continuity-rate count in a checkpoint of `n` fluid particles of this
/// 2D f64 scene without external forces: magic, version, dimension, real width; time, steps,
/// initial dt, fresh; five limits; n; the fluid columns (3 vectors, 3 reals); the
/// external-force count. The re-initialisation positions' count follows, then (both columns
/// empty) the at-rest flag and the largest kinetic energy of the rest test.
pub(crate) fn rate_count_at(n: usize) -> usize {
    let (vector, real) = (std::mem::size_of::<DVec2>(), std::mem::size_of::<f64>());
    8 + 4 + 4 + 4 + 4 * 8 + 5 * 8 + 8 + n * (3 * vector + 3 * real) + 8
}

#[test]
fn version_1_to_4_checkpoints_are_still_read() {
    // Version 1 had no continuity-rate column, version 2 no re-initialisation positions,
    // version 3 no at-rest flag and version 4 no largest kinetic energy of the rest test:
    // rebuild each from a version 5 file of the default scheme before its first
    // re-initialisation (both columns empty, the flag 0, no energy yet) by dropping those
    // columns' counts, the flag and the energy.
    let sim = collapse_after(5);
    let v5 = sim.checkpoint_bytes();
    let rate_count_at = rate_count_at(sim.fluid().len());
    assert_eq!(&v5[rate_count_at..rate_count_at + 32], &[0u8; 32], "both columns empty, not at rest");
    // Version 4 keeps both counts and the flag (24 bytes), version 3 both counts (16),
    // version 2 the rate column's (8), version 1 neither.
    for (version, kept) in [(1u32, 0), (2, 8), (3, 16), (4, 24)] {
        let mut old = [
            &v5[..rate_count_at],
            &v5[rate_count_at..rate_count_at + kept],
            &v5[rate_count_at + 32..v5.len() - 8],
        ]
        .concat();
        old[8..12].copy_from_slice(&version.to_le_bytes());
        let sum = sph_sim::core::Fnv1a::hash(&old);
        old.extend_from_slice(&sum.to_le_bytes());
        let mut restored = collapse();
        restored.restore_checkpoint_bytes(&old).unwrap();
        assert_eq!(restored.state_hash(), sim.state_hash(), "version {version}");
        let mut reference = collapse_after(5);
        let (a, b) = (reference.step().unwrap(), restored.step().unwrap());
        assert_eq!(a.dt.to_bits(), b.dt.to_bits(), "version {version}");
        assert_eq!(restored.state_hash(), reference.state_hash(), "version {version}");
    }
}

/// `bytes` (a checkpoint) with the 8 bytes at `at` replaced by `word` and the checksum made
/// to match, so that the parser behind the checksum sees the change.
fn with_word(bytes: &[u8], at: usize, word: [u8; 8]) -> Vec<u8> {
    let mut file = bytes[..bytes.len() - 8].to_vec();
    file[at..at + 8].copy_from_slice(&word);
    let sum = sph_sim::core::Fnv1a::hash(&file);
    file.extend_from_slice(&sum.to_le_bytes());
    file
}

#[test]
fn an_at_rest_flag_other_than_0_or_1_is_refused() {
    let sim = collapse_after(5);
    let bytes = sim.checkpoint_bytes();
    // After the rate and reference counts (both columns empty before the first
    // re-initialisation) comes the flag.
    let flag_at = rate_count_at(sim.fluid().len()) + 16;
    assert_eq!(&bytes[flag_at..flag_at + 8], &[0u8; 8], "not at rest");
    let bad = with_word(&bytes, flag_at, 2u64.to_le_bytes());
    let mut target = collapse();
    let before = target.state_hash();
    let err = target.restore_checkpoint_bytes(&bad).unwrap_err();
    assert!(
        matches!(err, CheckpointError::Mismatch { what, file: 2, .. } if what.contains("at-rest flag")),
        "{err}"
    );
    assert_eq!(target.state_hash(), before, "a refused file changes nothing");
}

#[test]
fn a_negative_or_non_finite_largest_kinetic_energy_is_refused() {
    let sim = collapse_after(5);
    let bytes = sim.checkpoint_bytes();
    // The energy follows the flag.
    let at = rate_count_at(sim.fluid().len()) + 24;
    for bad in [-1e-3, f64::NAN, f64::INFINITY] {
        let file = with_word(&bytes, at, bad.to_le_bytes());
        let mut target = collapse();
        let before = target.state_hash();
        let err = target.restore_checkpoint_bytes(&file).unwrap_err();
        assert!(
            matches!(err, CheckpointError::Invalid { what, value } if what.contains("kinetic energy") && value.to_bits() == bad.to_bits()),
            "{bad}: {err}"
        );
        assert_eq!(target.state_hash(), before, "a refused file changes nothing");
    }
}
