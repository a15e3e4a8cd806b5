//! A task with classical measures: the five index weights, the measures' weights, their
//! friction cones and the force-closure requirement ([`MeasuredTask`]). The search plans it
//! with its one engine (`crate::search::plan_with_measures`), the measures weighted as terms
//! of the composite beside the indices.

use super::{default_torque_scale, Measure, MeasureParams, MEASURES};
use crate::error::{GraspError, Result};
use crate::model::contact::ContactModel;
use crate::model::indices::N_INDICES;
use crate::model::problem::{check_weights, Problem, Task};

/// Number of measures.
pub(crate) const NM: usize = MEASURES.len();

/// Whether measure `m` needs every contact's normal under contact model `contact`: the
/// wrench-space measures always ([`Measure::needs_normals`]), the singular-value measures
/// ([`Measure::MinSingular`], [`Measure::EllipsoidVolume`]) when the model's `G` uses normals.
pub fn measure_needs_normals(m: Measure, contact: ContactModel) -> bool {
    m.needs_normals()
        || (contact.needs_normals() && matches!(m, Measure::MinSingular | Measure::EllipsoidVolume))
}

/// Whether the measures `which` need contact normals under `contact`: the one rule of
/// [`super::evaluate`], the planner and the Python layer.
pub fn measures_need_normals(which: &[Measure], contact: ContactModel) -> bool {
    which.iter().any(|&m| measure_needs_normals(m, contact))
}

/// A task with classical measures: the five index weights (which may all be 0), measure
/// weights, the friction cones' parameters and whether force closure is required.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredTask {
    weights: [f64; N_INDICES],
    /// Weight of each measure in [`MEASURES`] order; `None` when not in the task.
    measures: [Option<f64>; NM],
    friction: f64,
    cone_edges: usize,
    torque_scale: Option<f64>,
    require_force_closure: bool,
}

impl MeasuredTask {
    /// A task of index `weights` (5, finite, `>= 0`) and `(measure, weight)` pairs (finite,
    /// `>= 0`; a weight of 0 evaluates and reports the measure without ranking by it), with
    /// friction 0.5, 8 cone edges, the default torque scale and no force-closure requirement.
    ///
    /// # Errors
    /// [`GraspError::InvalidTask`] for a wrong number of weights, a negative or non-finite
    /// weight, a measure listed twice, or no positive weight at all.
    pub fn new(weights: &[f64], measures: &[(Measure, f64)]) -> Result<Self> {
        let bad = |m: String| Err(GraspError::InvalidTask(m));
        let w = check_weights(weights)?;
        let mut m = [None; NM];
        for &(name, v) in measures {
            if !v.is_finite() || v < 0.0 {
                return bad(format!(
                    "the weight of measure {} must be finite and >= 0, got {v}",
                    name.name()
                ));
            }
            if m[name as usize].replace(v).is_some() {
                return bad(format!("measure {} is listed twice", name.name()));
            }
        }
        if !w.iter().chain(m.iter().flatten()).any(|&v| v > 0.0) {
            return bad("at least one weight must be positive".into());
        }
        Ok(MeasuredTask {
            weights: w,
            measures: m,
            friction: 0.5,
            cone_edges: 8,
            torque_scale: None,
            require_force_closure: false,
        })
    }

    /// The same with friction coefficient `mu`.
    #[must_use]
    pub fn friction(mut self, mu: f64) -> Self {
        self.friction = mu;
        self
    }

    /// The same with `k` cone edges (spatial contacts).
    #[must_use]
    pub fn cone_edges(mut self, k: usize) -> Self {
        self.cone_edges = k;
        self
    }

    /// The same with a torque scale (`None`: [`default_torque_scale`] of the problem).
    #[must_use]
    pub fn torque_scale(mut self, s: Option<f64>) -> Self {
        self.torque_scale = s;
        self
    }

    /// The same with or without the force-closure requirement.
    #[must_use]
    pub fn require_force_closure(mut self, on: bool) -> Self {
        self.require_force_closure = on;
        self
    }

    /// Checks the friction cones' parameters (as [`MeasureParams::validate`] does, with
    /// a default torque scale standing in for `None`).
    ///
    /// # Errors
    /// [`GraspError::InvalidTask`] for a negative or non-finite friction, fewer than 3 cone
    /// edges, or a torque scale that is not finite and positive.
    pub fn validate(&self) -> Result<()> {
        MeasureParams::new(self.torque_scale.unwrap_or(1.0))
            .friction(self.friction)
            .cone_edges(self.cone_edges)
            .validate()
            .map_err(|e| match e {
                GraspError::InvalidArgument(m) => GraspError::InvalidTask(m),
                other => other,
            })
    }

    /// Whether planning needs the classical measures: a measure in the task, or force
    /// closure required.
    pub fn uses_measures(&self) -> bool {
        self.require_force_closure || self.measures.iter().any(Option::is_some)
    }

    /// The index weights.
    pub fn weights(&self) -> &[f64; N_INDICES] {
        &self.weights
    }

    /// The weight of measure `m` (`Some(0.0)`: evaluated and reported, not ranked by),
    /// `None` when the task does not have it.
    pub fn measure_weight(&self, m: Measure) -> Option<f64> {
        self.measures[m as usize]
    }

    /// Whether only force-closure candidates are ranked.
    pub fn requires_force_closure(&self) -> bool {
        self.require_force_closure
    }

    /// The friction coefficient of the cones.
    pub fn friction_coefficient(&self) -> f64 {
        self.friction
    }

    /// The measures evaluated and reported, in [`MEASURES`] order: those of the task and
    /// force closure when it is required.
    pub fn wanted(&self) -> Vec<Measure> {
        MEASURES
            .iter()
            .copied()
            .filter(|&m| {
                self.measures[m as usize].is_some()
                    || (self.require_force_closure && m == Measure::ForceClosure)
            })
            .collect()
    }

    /// The measure parameters for `problem`: the task's friction, cone edges and torque
    /// scale (default `1 / L`), the centre at the origin, the problem's contact model.
    ///
    /// # Errors
    /// [`GraspError::InvalidArgument`] for parameters [`MeasureParams::validate`] refuses.
    pub fn params(&self, problem: &Problem) -> Result<MeasureParams> {
        let scale = self
            .torque_scale
            .unwrap_or_else(|| default_torque_scale(problem));
        let p = MeasureParams::new(scale)
            .friction(self.friction)
            .cone_edges(self.cone_edges)
            .centre([0.0; 3])
            .contact(problem.contact());
        p.validate()?;
        super::check_hull_size(problem.fingers(), problem.dim(), &p, &self.wanted())?;
        Ok(p)
    }
}

impl From<&Task> for MeasuredTask {
    /// The task of the five indices alone: no measure, no force-closure requirement.
    fn from(task: &Task) -> Self {
        MeasuredTask {
            weights: *task.weights(),
            measures: [None; NM],
            friction: 0.5,
            cone_edges: 8,
            torque_scale: None,
            require_force_closure: false,
        }
    }
}
