//! The registered cases.

pub(crate) mod dam_break;
mod energy;
pub(crate) mod flow;
pub(crate) mod hydrostatic;
mod kernels;
mod kolmogorov;
mod mls;
mod momentum;
mod neighbors;
pub(crate) mod poiseuille;
pub(crate) mod surface;
mod surface_3d;
pub(crate) mod taylor_green;
pub(crate) mod viscoplastic;

use crate::Case;

/// The `oscillating-drop` case's scene, for checking a surface-tension model of one's own
/// against the same start: the lattice-cut ellipse ([`ellipse_scene`]), its viscosity
/// ([`DROP_ETA`], Pa s) and Rayleigh's mode-2 period ([`drop_period`], s); and the
/// `contact-angle` case's scene ([`cap_scene`], or [`cap_scene_on`] on other walls: the block
/// on a wetting floor, radius [`CAP_R`], run for [`CAP_T`] at each of the requested
/// [`ANGLES`]) and its measure: [`fitted_cap_angle`], the contact angle of the circle or
/// sphere a drop's free-surface particles lie on (2D and 3D; the case takes the particles
/// from `Simulation::free_surface`), with [`cap_angle`] from the cap's height and base
/// beside it;
/// [`ZeroCrossings`] measures a period the way the `oscillating-drop` case does, and
/// [`print_mode_crossings`] follows a run's mode with it and prints what it finds; the
/// scenes come without particle shifting, and the cases add [`LINE_SHIFTING`] to the line
/// tension's.
pub use surface::{
    ANGLES, CAP_R, CAP_T, CapFit, DROP_ETA, LINE_SHIFTING, ZeroCrossings, cap_angle, cap_scene, cap_scene_on,
    drop_broke_up, drop_period, ellipse_scene, fitted_cap_angle, print_mode_crossings,
};

/// Every case, in report order.
pub(crate) const ALL: &[Case] = &[
    Case {
        name: "kernel-normalisation",
        description: "B.1: integral of W = 1 for Wendland C2/C4 and the cubic spline, 2D and 3D",
        run: kernels::normalisation,
        quick: None,
    },
    Case {
        name: "lattice-sums",
        description: "A.1/B.1: plain density sum, gradient consistency, Morris Laplacian at h/d = 1.15",
        run: kernels::lattice,
        quick: None,
    },
    Case {
        name: "mls-density",
        description: "A.2/B.1: MLS density = rho0 on a uniform block (bulk, free surface, corner); plain-sum bias",
        run: mls::density,
        quick: None,
    },
    Case {
        name: "neighbor-search",
        description: "cell-grid neighbor lists equal brute force on a jittered block, Seq = Rayon",
        run: neighbors::brute_force,
        quick: None,
    },
    Case {
        name: "poiseuille",
        description: "B.3: plane Poiseuille start-up (Morris 1997), e_inf < 2 % of the centreline at 0.0225/0.225/1 s",
        run: poiseuille::poiseuille,
        quick: Some(20),
    },
    Case {
        name: "couette",
        description: "B.3: Couette start-up with a moving upper plate, e_inf < 2 % of the plate speed",
        run: poiseuille::couette,
        quick: Some(20),
    },
    Case {
        name: "taylor-green",
        description: "B.6: periodic Taylor-Green vortex at Re = 100, fitted decay rate within 5 % of -8 pi^2 nu/L^2",
        run: taylor_green::run,
        quick: Some(20),
    },
    Case {
        name: "kolmogorov",
        description: "periodic Kolmogorov flow start-up under tau0 = 1 Pa, within 2 % of u0 of the analytic A(t); reported: does it flow under 100 Pa - 10 kPa of background pressure, and with the Kondo cohesion?",
        run: kolmogorov::run,
        quick: Some(16),
    },
    Case {
        name: "hydrostatic",
        description: "B.2: 2D water column at rest after 2 s: pressure e_2 < 2 %, spurious speed < 1e-3 sqrt(gH), no wall penetration",
        run: hydrostatic::run_2d,
        quick: Some(20),
    },
    Case {
        name: "hydrostatic-3d",
        description: "B.2 in 3D: water column in a square tank after 1 s, same checks",
        run: hydrostatic::run_3d,
        quick: Some(8),
    },
    Case {
        name: "dam-break",
        description: "B.7: 2D dam break (a = 0.05715 m, height 2a), surge front within 10 % of Martin & Moyce 1952 for 1 <= T <= 3",
        run: dam_break::run,
        quick: Some(20),
    },
    Case {
        name: "laplace",
        description: "B.8(a): 2D square drop relaxes to a circle; pressure jump within 10 % of sigma/R at R/d >= 20 (Kondo and Akinci)",
        run: surface::laplace,
        quick: Some(10),
    },
    Case {
        name: surface_3d::CASE_LAPLACE_3D,
        description: "B.8(a) in 3D: cube relaxes to a sphere; pressure jump within 10 % of 2 sigma/R at R/d = 10 (Kondo and Akinci; Kondo with continuity alone reported)",
        run: surface_3d::laplace_3d,
        quick: Some(6),
    },
    Case {
        name: "oscillating-drop",
        description: "B.8(b): 2D mode-2 drop oscillation, period within 10 % of 2 pi/omega, omega^2 = 6 sigma/(rho R^3) (Kondo and Akinci)",
        run: surface::oscillating_drop,
        quick: Some(10),
    },
    Case {
        name: "contact-angle",
        description: "B.8(c): 2D drop on a flat wall, zero gravity; static angle within 10 deg of theta = 60..160 deg (Kondo and Akinci)",
        run: surface::contact_angle,
        quick: Some(8),
    },
    COHESION_STABILITY,
    Case {
        name: "momentum",
        description: "B.10: a free droplet (no gravity, no walls, all pair forces, cohesion included) conserves linear momentum to 1e-12 per step",
        run: momentum::run,
        quick: Some(20),
    },
    Case {
        name: "energy",
        description: "B.10: energy audit |E(t) - E(0) + int Phi dt| < 1 % of the energy scale over the oscillating drop (and inviscid) and the dam break",
        run: energy::run,
        quick: Some(10),
    },
    Case {
        name: "bingham-poiseuille",
        description: "B.4: Bingham slot (Cross m = 1, eta0 = 100 eta_B): profile and plug velocity against the exact regularised solution, plug width; no-flow repeat at tau_B = 2 G H (creep profile)",
        run: viscoplastic::bingham,
        quick: Some(8),
    },
    Case {
        name: "power-law-poiseuille",
        description: "B.5: power-law slot, n = 0.5 and 1.5, and Cross slots, m = 1 and 0.5: profile within 2 % of the closed form / exact quadrature",
        run: viscoplastic::power_law,
        quick: Some(10),
    },
    VISCOUS_STIFFNESS,
    YIELD_STRESS_SWEEP,
];

/// The `cohesion-stability` case, also in the stress suite.
pub(crate) const COHESION_STABILITY: Case = Case {
    name: "cohesion-stability",
    description: "C.3/C.4: sigma x 10 keeps pairs above 0.5 d without pairing; a resting drop's kinetic energy stays below 1e-4 of its surface energy over 1e5 steps",
    run: surface::stability,
    quick: Some(8),
};

/// The `viscous-stiffness` case, also in the stress suite.
pub(crate) const VISCOUS_STIFFNESS: Case = Case {
    name: "viscous-stiffness",
    description: "C.2: eta0/eta_B = 1e3, 1e4, 1e5 stable with adaptive dt; 2x the viscous limit refused, and blows up (reported) when forced",
    run: viscoplastic::stiffness,
    quick: Some(6),
};

/// The `yield-stress-sweep` case, also in the stress suite.
pub(crate) const YIELD_STRESS_SWEEP: Case = Case {
    name: "yield-stress-sweep",
    description: "C.1: slag block on an inclined ribbed wall, tau_B = 0..200 Pa: finite, eta in bounds, retained fraction non-decreasing",
    run: viscoplastic::yield_sweep,
    quick: Some(6),
};
