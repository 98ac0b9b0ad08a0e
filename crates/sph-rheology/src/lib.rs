//! # sph-rheology
//!
//! Apparent-viscosity models and the passes that use them (physics.md §A.5): `Newtonian`,
//! `Cross` (Cross 1965) standing in for Bingham plastics through the Shao & Lo mapping,
//! Papanastasiou, Herschel-Bulkley, Carreau and power-law models; the shear rate
//! `gdot = sqrt(2 D:D)` from the SPH velocity gradient; and the Morris viscous force with a
//! choice of pair average.
//!
//! Status: a documented skeleton; the models arrive with the rheology work. It holds no public
//! items yet.
