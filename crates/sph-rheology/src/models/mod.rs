//! The viscosity models, one per file.

mod biviscosity;
mod carreau;
mod cross;
mod herschel_bulkley;
mod newtonian;
mod papanastasiou;
mod power_law;

pub use biviscosity::BiViscosity;
pub use carreau::CarreauYasuda;
pub use cross::{Cross, CrossMapping};
pub use herschel_bulkley::HerschelBulkley;
pub use newtonian::Newtonian;
pub use papanastasiou::BinghamPapanastasiou;
pub use power_law::PowerLaw;
