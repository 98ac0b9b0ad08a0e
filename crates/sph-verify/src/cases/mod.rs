//! The registered cases.

mod flow;
mod hydrostatic;
mod kernels;
mod mls;
mod neighbors;
mod poiseuille;
mod taylor_green;

use crate::Case;

/// Every case, in report order.
pub(crate) const ALL: &[Case] = &[
    Case {
        name: "kernel-normalisation",
        description: "B.1: integral of W = 1 for Wendland C2/C4 and the cubic spline, 2D and 3D",
        run: kernels::normalisation,
    },
    Case {
        name: "lattice-sums",
        description: "A.1/B.1: plain density sum, gradient consistency, Morris Laplacian at h/d = 1.15",
        run: kernels::lattice,
    },
    Case {
        name: "mls-density",
        description: "A.2/B.1: MLS density = rho0 on a uniform block (bulk, free surface, corner); plain-sum bias",
        run: mls::density,
    },
    Case {
        name: "neighbor-search",
        description: "cell-grid neighbor lists equal brute force on a jittered block, Seq = Rayon",
        run: neighbors::brute_force,
    },
    Case {
        name: "poiseuille",
        description: "B.3: plane Poiseuille start-up (Morris 1997), e_inf < 2 % of the centreline at 0.0225/0.225/1 s",
        run: poiseuille::poiseuille,
    },
    Case {
        name: "couette",
        description: "B.3: Couette start-up with a moving upper plate, e_inf < 2 % of the plate speed",
        run: poiseuille::couette,
    },
    Case {
        name: "taylor-green",
        description: "B.6: periodic Taylor-Green vortex at Re = 100, fitted decay rate within 5 % of -8 pi^2 nu/L^2",
        run: taylor_green::run,
    },
    Case {
        name: "hydrostatic",
        description: "B.2: 2D water column at rest after 2 s: pressure e_2 < 2 %, spurious speed < 1e-3 sqrt(gH), no wall penetration",
        run: hydrostatic::run_2d,
    },
    Case {
        name: "hydrostatic-3d",
        description: "B.2 in 3D: water column in a square tank after 1 s, same checks",
        run: hydrostatic::run_3d,
    },
];
