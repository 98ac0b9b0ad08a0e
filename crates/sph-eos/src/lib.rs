//! # sph-eos
//!
//! Equations of state for weakly compressible SPH: the Tait equation
//! `p = (c^2 rho0 / gamma) [(rho/rho0)^gamma - 1]` with gamma = 7 (Natsui et al. 2020, Eq. 4;
//! Monaghan 1994) and a linear equation `p = c^2 (rho - rho0)`, behind one trait with the
//! inverse `rho(p)` and the sound speed (physics.md §A.4).
//!
//! Status: this crate is a documented skeleton; the models arrive with the Newtonian WCSPH
//! solver. It holds no public items yet.
