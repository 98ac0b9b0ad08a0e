//! Integration tests of sph-kernels.

mod corrections;
mod kernels;
