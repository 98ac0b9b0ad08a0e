//! The [`Pass`] trait, [`Needs`] flags, and static composition of passes.

use core::ops::{BitOr, BitOrAssign};

use crate::{Csr, Par, Particles, Space};

/// A set of per-particle fields or services a pass reads or provides.
///
/// A scheme collects the [`Pass::needs`] of its passes and only computes what some pass needs:
/// a scene without a rheology pass never allocates or sweeps shear rates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Needs(u32);

impl Needs {
    /// Nothing.
    pub const NONE: Self = Self(0);
    /// The fluid-fluid neighbor list.
    pub const NEIGHBORS: Self = Self(1);
    /// Neighbor lists from the fluid to wall particle sets.
    pub const WALL_NEIGHBORS: Self = Self(1 << 1);
    /// Current densities.
    pub const DENSITY: Self = Self(1 << 2);
    /// Current pressures (the equation of state has run).
    pub const PRESSURE: Self = Self(1 << 3);
    /// Per-particle gradient-correction matrices B_i^-1.
    pub const GRADIENT_CORRECTION: Self = Self(1 << 4);
    /// Per-particle shear rates.
    pub const SHEAR_RATE: Self = Self(1 << 5);
    /// Per-particle apparent viscosities.
    pub const VISCOSITY: Self = Self(1 << 6);
    /// Per-particle surface normals.
    pub const NORMALS: Self = Self(1 << 7);

    /// True if every flag of `other` is set in `self`.
    #[inline]
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }

    /// True if no flag is set.
    #[inline]
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Flags set in either.
    #[inline]
    pub const fn union(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }

    /// Flags of `self` not in `other`.
    #[inline]
    pub const fn difference(self, other: Self) -> Self {
        Self(self.0 & !other.0)
    }
}

impl BitOr for Needs {
    type Output = Self;
    fn bitor(self, rhs: Self) -> Self {
        self.union(rhs)
    }
}

impl BitOrAssign for Needs {
    fn bitor_assign(&mut self, rhs: Self) {
        *self = self.union(rhs);
    }
}

/// Errors a pass reports from [`Pass::run`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PassError {
    /// A pass produced a NaN or infinite value.
    #[error("pass {pass}: {quantity} of particle {particle} is not finite ({value})")]
    NonFinite {
        /// Name of the pass.
        pass: &'static str,
        /// Particle index.
        particle: usize,
        /// Which quantity.
        quantity: &'static str,
        /// The value found.
        value: f64,
    },
    /// A field the pass needs was not provided by any earlier pass or the scheme.
    #[error("pass {pass}: needs a field that nothing provides ({missing:?})")]
    MissingInput {
        /// Name of the pass.
        pass: &'static str,
        /// The missing flags.
        missing: Needs,
    },
    /// A pass-specific failure.
    #[error("pass {pass}: {message}")]
    Failed {
        /// Name of the pass.
        pass: &'static str,
        /// What went wrong, lowercase.
        message: String,
    },
}

/// What a pass sees while it runs: the particle set it updates and the shared step state.
#[derive(Debug)]
#[non_exhaustive]
pub struct PassContext<'a, S: Space> {
    /// The particle set the pass updates (its own output columns).
    pub particles: &'a mut Particles<S>,
    /// The neighbor list of `particles` against itself (self included).
    pub neighbors: &'a Csr,
    /// Simulated time at the start of the step, s.
    pub time: S::Real,
    /// Time step, s.
    pub dt: S::Real,
    /// How sweeps run.
    pub par: Par,
}

impl<'a, S: Space> PassContext<'a, S> {
    /// A context over `particles` with their `neighbors`, at `time` (s) with step `dt` (s).
    pub fn new(
        particles: &'a mut Particles<S>,
        neighbors: &'a Csr,
        time: S::Real,
        dt: S::Real,
        par: Par,
    ) -> Self {
        Self { particles, neighbors, time, dt, par }
    }
}

/// One sweep of a step: density, equation of state, shear rate, a force, ...
///
/// Passes own their extra per-particle fields: [`Pass::resize`] and [`Pass::permute`] keep
/// those in step with the particle set. Compose passes statically with tuples (run in order),
/// `()` (nothing), `Option<P>` (a runtime switch); `Box<dyn Pass<S>>` is the dynamic escape
/// hatch for embedders.
pub trait Pass<S: Space>: Send {
    /// Short name for reports and errors.
    fn name(&self) -> &'static str;
    /// Fields and services the pass reads.
    fn needs(&self) -> Needs {
        Needs::NONE
    }
    /// Fields the pass computes for later passes.
    fn provides(&self) -> Needs {
        Needs::NONE
    }
    /// The first pass (by name) whose needs are not met when `available` is provided before it
    /// runs, with what it lacks; `None` when every need is met. Compositions report the member,
    /// not themselves.
    fn unmet(&self, available: Needs) -> Option<(&'static str, Needs)> {
        let missing = self.needs().difference(available);
        (!missing.is_empty()).then(|| (self.name(), missing))
    }
    /// The particle count changed to `n`: resize the pass's own fields.
    fn resize(&mut self, n: usize) {
        let _ = n;
    }
    /// Particles were reordered (`new[k] = old[perm[k]]`): reorder the pass's own fields.
    fn permute(&mut self, perm: &[u32]) {
        let _ = perm;
    }
    /// Runs the sweep.
    fn run(&mut self, ctx: &mut PassContext<'_, S>) -> Result<(), PassError>;
}

impl<S: Space> Pass<S> for () {
    fn name(&self) -> &'static str {
        "none"
    }
    fn run(&mut self, _ctx: &mut PassContext<'_, S>) -> Result<(), PassError> {
        Ok(())
    }
}

impl<S: Space, P: Pass<S>> Pass<S> for Option<P> {
    fn name(&self) -> &'static str {
        self.as_ref().map_or("none", Pass::name)
    }
    fn unmet(&self, available: Needs) -> Option<(&'static str, Needs)> {
        self.as_ref().and_then(|p| p.unmet(available))
    }
    fn needs(&self) -> Needs {
        self.as_ref().map_or(Needs::NONE, Pass::needs)
    }
    fn provides(&self) -> Needs {
        self.as_ref().map_or(Needs::NONE, Pass::provides)
    }
    fn resize(&mut self, n: usize) {
        if let Some(p) = self {
            p.resize(n);
        }
    }
    fn permute(&mut self, perm: &[u32]) {
        if let Some(p) = self {
            p.permute(perm);
        }
    }
    fn run(&mut self, ctx: &mut PassContext<'_, S>) -> Result<(), PassError> {
        match self {
            Some(p) => p.run(ctx),
            None => Ok(()),
        }
    }
}

impl<S: Space> Pass<S> for Box<dyn Pass<S>> {
    fn name(&self) -> &'static str {
        (**self).name()
    }
    fn unmet(&self, available: Needs) -> Option<(&'static str, Needs)> {
        (**self).unmet(available)
    }
    fn needs(&self) -> Needs {
        (**self).needs()
    }
    fn provides(&self) -> Needs {
        (**self).provides()
    }
    fn resize(&mut self, n: usize) {
        (**self).resize(n);
    }
    fn permute(&mut self, perm: &[u32]) {
        (**self).permute(perm);
    }
    fn run(&mut self, ctx: &mut PassContext<'_, S>) -> Result<(), PassError> {
        (**self).run(ctx)
    }
}

macro_rules! impl_tuple_pass {
    ($($p:ident : $idx:tt),+) => {
        impl<S: Space, $($p: Pass<S>),+> Pass<S> for ($($p,)+) {
            fn name(&self) -> &'static str {
                "sequence"
            }
            fn needs(&self) -> Needs {
                // Needs of a later pass that an earlier one provides are internal to the tuple.
                let mut provided = Needs::NONE;
                let mut needs = Needs::NONE;
                $(
                    needs |= self.$idx.needs().difference(provided);
                    provided |= self.$idx.provides();
                )+
                needs
            }
            fn provides(&self) -> Needs {
                Needs::NONE $(| self.$idx.provides())+
            }
            fn unmet(&self, available: Needs) -> Option<(&'static str, Needs)> {
                let mut available = available;
                $(
                    if let Some(m) = self.$idx.unmet(available) {
                        return Some(m);
                    }
                    available |= self.$idx.provides();
                )+
                None
            }
            fn resize(&mut self, n: usize) {
                $(self.$idx.resize(n);)+
            }
            fn permute(&mut self, perm: &[u32]) {
                $(self.$idx.permute(perm);)+
            }
            fn run(&mut self, ctx: &mut PassContext<'_, S>) -> Result<(), PassError> {
                $(self.$idx.run(ctx)?;)+
                Ok(())
            }
        }
    };
}

impl_tuple_pass!(A: 0);
impl_tuple_pass!(A: 0, B: 1);
impl_tuple_pass!(A: 0, B: 1, C: 2);
impl_tuple_pass!(A: 0, B: 1, C: 2, D: 3);
impl_tuple_pass!(A: 0, B: 1, C: 2, D: 3, E: 4);
impl_tuple_pass!(A: 0, B: 1, C: 2, D: 3, E: 4, F: 5);
impl_tuple_pass!(A: 0, B: 1, C: 2, D: 3, E: 4, F: 5, G: 6);
impl_tuple_pass!(A: 0, B: 1, C: 2, D: 3, E: 4, F: 5, G: 6, H: 7);
