//! Models against their formulas and limits; the shear rate of linear velocity fields.

mod models;
mod shear;
