//! # sph-surface-tension
//!
//! Surface tension by the inter-particle potential of Kondo, Koshizuka, Suzuki & Takimoto
//! (2007), `F_ij = C (r - d)(r - 2h) e_ij` with `C` calibrated from sigma by the lattice sum
//! `S_E`, wall wettability from a contact angle, and one classic alternative for comparison
//! (physics.md §A.3).
//!
//! Status: a documented skeleton; the models arrive with the surface-tension work. It holds no
//! public items yet.
