//! # sph-post
//!
//! Post-processing of liquid in a packed bed (physics.md §A.7), on plain particle arrays so it
//! works on any solver's output:
//!
//! - [`droplets`]: connected components of liquid particles (union-find over pairs closer than
//!   a link length), with per-droplet volume, centroid and particle count;
//! - [`StaticClassifier`] and [`holdup`]: static (held) against dynamic (moving) liquid and the
//!   holdup fractions per unit bed volume;
//! - [`vertical_profile`]: liquid volume per horizontal slab;
//! - [`coincidence`]: how much of one run's holdup volume sits where another run's does;
//! - [`piece_contacts`] and [`projected_areas`]: droplets touching each solid piece against the
//!   piece's projected area (the paper's Fig. 9);
//! - [`nearest_distances`] and [`Crowding`]: each particle's distance to its nearest
//!   neighbour, the smallest pair distance and the fraction of crowded particles (the
//!   clumping test of physics.md §C.3);
//! - [`log_histogram`], [`fit_through_origin`], [`convex_hull_area`]: the statistics behind
//!   the droplet-size and projected-area figures;
//! - [`modified_capillary_number`] and [`ohgusu_static_holdup`]: the Ohgusu et al. (1992)
//!   correlation.
//!
//! - [`output`]: VTU particle files for ParaView and CSV tables, written atomically;
//! - [`plot`]: PNG charts (lines, points, histograms; linear or log axes), written atomically.
//!
//! Volumes are m^3 in 3D (m^2 in 2D), lengths m, speeds m/s.

mod capillary;
mod droplets;
mod error;
mod holdup;
pub mod output;
mod pieces;
pub mod plot;
mod spacing;
mod stats;

pub use capillary::{modified_capillary_number, ohgusu_static_holdup};
pub use droplets::{Coincidence, Droplet, Droplets, coincidence, droplets};
pub use error::PostError;
pub use holdup::{Holdup, StaticClassifier, holdup, vertical_profile};
pub use pieces::{PieceContact, piece_contacts, projected_areas};
pub use spacing::{Crowding, nearest_distances};
pub use stats::{Bin, convex_hull_area, fit_through_origin, log_histogram};
