//! # sph-boundary
//!
//! Wall and solid particle sets: fixed and moving walls, the no-slip treatment of Adami, Hu &
//! Adams (2012), geometry sampling (boxes, planes, cylinders, spheres, cones) with enough
//! layers to cover the kernel support, STL import and packed-bed generation (physics.md §A.3).
//!
//! Status: a documented skeleton; the wall treatment arrives with the WCSPH solver. It holds
//! no public items yet.
