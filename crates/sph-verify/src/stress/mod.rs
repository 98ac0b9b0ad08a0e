//! The stress suite of physics.md §C: numerical robustness, each test with its figure and a
//! pass/fail like the verification cases (`sph-verify stress [NAME...]`).

mod determinism;
mod isolated;
mod long_run;
mod penetration;
mod sensitivity;

use crate::Case;
use crate::cases::{COHESION_STABILITY, VISCOUS_STIFFNESS, YIELD_STRESS_SWEEP};

/// Every stress test, in report order. The first three are verification cases as well (run
/// once in the quick tier, by the verification test).
pub(crate) const ALL: &[Case] = &[
    YIELD_STRESS_SWEEP,
    VISCOUS_STIFFNESS,
    COHESION_STABILITY,
    Case {
        name: "long-run",
        description: "C.4: hydrostatic tank (settled 50 s) and resting drop (settled 1 s) for 1e5 steps (--steps), default density scheme and continuity alone: KE < 1e-6 rho g H^3, centroid drift < 0.1 d, no heating",
        run: long_run::long_run,
        quick: Some(10),
    },
    Case {
        name: "penetration",
        description: "C.5: slag drop at 2 m/s on a coke-like disc, 1-3 d gaps, 3- and 2-layer plates: no fluid inside a solid or through a plate",
        run: penetration::penetration,
        quick: Some(5),
    },
    Case {
        name: "isolated-particles",
        description: "C.6: single particles, pairs, 3-particle filaments (Cross, MLS, free and on a floor): finite, eta in [eta_B, eta0], MLS falls back",
        run: isolated::isolated,
        quick: Some(200),
    },
    Case {
        name: "viscosity-contrast",
        description: "C.7: plug (eta0) next to yielded (eta_B) fluid in the Bingham slot, each pair-viscosity mean: eta in bounds, no checkerboard",
        run: crate::cases::viscoplastic::contrast,
        quick: Some(8),
    },
    Case {
        name: "sound-speed",
        description: "C.8: ribbed-wall slag block at c = 20, 40, 80 m/s: retained fraction and front change < 5 % from 40 to 80 m/s",
        run: sensitivity::sound_speed,
        // At 6 across the front's 95th percentile is the second particle from the front of 24
        // and moves 5.8 % from c = 40 to 80 m/s; 7, 8 and 12 across give 0.06, 1.6 and 3.1 %.
        quick: Some(8),
    },
    Case {
        name: "resolution",
        description: "C.9: 3D slag drop through the gap between two spheres at d = 2, 1 (0.5) mm: retained fraction converges, tau_B retains more",
        run: sensitivity::resolution,
        quick: Some(3),
    },
    Case {
        name: "determinism",
        description: "C.10: 1 vs 2 threads, sequential, run to run bitwise equal; coincidence of identical runs 100 %; 1e-9 m noise floor",
        run: determinism::determinism,
        quick: Some(6),
    },
];
