//! Scenes behind the workspace's examples, as a library so that tests can run them small.
//!
//! - [`coke_bed`]: the paper's trickle flow of slag through a packed coke bed (Natsui et al.
//!   2020), reduced in size; `cargo run --release --example coke_bed`.

pub mod coke_bed;
