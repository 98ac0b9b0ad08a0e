//! Scenes behind the workspace's examples, as a library so that tests can run them small.
//!
//! - [`coke_bed`]: the paper's trickle flow of slag through a packed coke bed (Natsui et al.
//!   2020), reduced in size; `cargo run --release --example coke_bed`.
//! - [`funnel`]: the paper's appendix case, a liquid or suspension draining from a conical
//!   funnel and where its outflowing column breaks; `cargo run --release --example funnel`.

pub mod coke_bed;
pub mod funnel;
