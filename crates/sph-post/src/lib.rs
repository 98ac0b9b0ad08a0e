//! # sph-post
//!
//! Post-processing (physics.md §A.7): liquid holdup (total, static, dynamic), droplets by
//! connected components, vertical profiles, histograms, error norms against references, and
//! VTK/CSV writers.
//!
//! Status: a documented skeleton; the analyses arrive with the coke-bed work. It holds no
//! public items yet.
