//! The compiled model the solver runs (the `model` of a package): the system (ANCF
//! structure, rigid and FFR bodies, joints, force terms, the velocity transformation B) and
//! its solver settings. Immutable; statics and dynamics make their own state from it.

use crate::dynamics::DynamicSettings;
use crate::multibody::system::MultibodySystem;
use crate::statics::StaticSettings;
use serde::{Deserialize, Serialize};

/// A compiled model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Model {
    pub system: MultibodySystem,
    pub statics: StaticSettings,
    /// The `[dynamics]` settings, when the input gives them.
    pub dynamics: Option<DynamicSettings>,
}

/// What a run may change in the model's own `[dynamics]` settings.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunOptions {
    /// End time override (s).
    pub t_end: Option<f64>,
    /// Step override (s).
    pub dt: Option<f64>,
    /// Record a sample after every step instead of at the output interval.
    pub every_step: bool,
    /// Keep the structural coordinates in every sample.
    pub record_coordinates: bool,
}

/// Why the settings of a run cannot be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunSettingsError {
    #[error("model `{model}`: no [dynamics] table; give --t-end and --dt")]
    NoDynamics { model: String },
    #[error("--t-end must be after the start (0 s), got {0}")]
    EndTime(f64),
    #[error("--dt must be positive, got {0}")]
    Step(f64),
}

impl Model {
    /// The model's `[dynamics]` settings with `options` applied.
    pub fn dynamic_settings(
        &self,
        options: &RunOptions,
    ) -> Result<DynamicSettings, RunSettingsError> {
        if self.dynamics.is_none() && (options.t_end.is_none() || options.dt.is_none()) {
            return Err(RunSettingsError::NoDynamics {
                model: self.system.structural.name.clone(),
            });
        }
        let mut settings = self.dynamics.clone().unwrap_or_default();
        if let Some(t) = options.t_end {
            if !(t > 0.0 && t.is_finite()) {
                return Err(RunSettingsError::EndTime(t));
            }
            settings.t_end = t;
        }
        if let Some(h) = options.dt {
            if !(h > 0.0 && h.is_finite()) {
                return Err(RunSettingsError::Step(h));
            }
            settings.step = h;
        }
        if options.every_step {
            settings.output_interval = None;
        }
        settings.record_coordinates = options.record_coordinates;
        Ok(settings)
    }
}
