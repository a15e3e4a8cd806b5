//! What to plan: the [`Problem`] (fingers' regions and their sampling) and the [`Task`] (the
//! weights of the composite index). Both validate on construction, so everything downstream
//! can assume well-formed input.

use crate::error::{problem_err, GraspError, Result};
pub use crate::model::contact::ContactModel;
use crate::model::geometry::{Dim, Region, BYTES_PER_SAMPLE};
use crate::model::indices::{UncertaintyMode, N_INDICES};

/// Largest number of fingers a problem may have (the kernels' stack buffers hold this many).
pub const MAX_FINGERS: usize = 16;

/// A grasp-planning problem: one feasible region per finger, sampled `samples[i]` times.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    dim: Dim,
    regions: Vec<Region>,
    samples: Vec<usize>,
    uncertainty: UncertaintyMode,
    contact: ContactModel,
}

impl Problem {
    /// A problem with one region per finger and the per-finger sample counts.
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] for fewer than 2 or more than [`MAX_FINGERS`] regions,
    /// a sample list of the wrong length, a sample count of 0, non-finite or degenerate
    /// regions (a coordinate beyond [`crate::model::geometry::MAX_COORDINATE`] included), or
    /// a planar problem with a non-zero `z` coordinate; [`GraspError::ResourceLimit`] for a
    /// region of more than [`crate::model::geometry::MAX_REGION_SAMPLES`] samples or sample
    /// arrays beyond the memory available.
    pub fn new(dim: Dim, regions: Vec<Region>, samples: Vec<usize>) -> Result<Self> {
        let nf = regions.len();
        if nf < 2 {
            return Err(problem_err!(
                "a grasp needs at least 2 regions (fingers), got {nf}"
            ));
        }
        if nf > MAX_FINGERS {
            return Err(problem_err!(
                "at most {MAX_FINGERS} fingers are supported, got {nf}"
            ));
        }
        if samples.len() != nf {
            return Err(problem_err!(
                "samples must have one count per region: {nf} regions, {} counts",
                samples.len()
            ));
        }
        for (i, (r, &n)) in regions.iter().zip(&samples).enumerate() {
            r.validate(n).map_err(|e| match e {
                GraspError::ResourceLimit(m) => {
                    GraspError::ResourceLimit(format!("region {i}: {m}"))
                }
                e => problem_err!("region {i}: {}", strip(&e)),
            })?;
            if dim == Dim::Planar {
                let (lo, hi) = r.bounding_box();
                if lo[2] != 0.0 || hi[2] != 0.0 {
                    return Err(problem_err!("region {i}: a planar region must have z = 0"));
                }
            }
        }
        let problem = Problem {
            dim,
            regions,
            samples,
            uncertainty: UncertaintyMode::Relative,
            contact: ContactModel::PointFriction,
        };
        problem.candidate_count()?;
        problem.check_sample_memory()?;
        Ok(problem)
    }

    /// The same problem with another uncertainty convention.
    #[must_use]
    pub fn with_uncertainty(mut self, mode: UncertaintyMode) -> Self {
        self.uncertainty = mode;
        self
    }

    /// The same problem with another contact model.
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] when the model needs contact normals and a region has
    /// none (naming the region), or for a soft finger in the plane.
    pub fn with_contact(mut self, contact: ContactModel) -> Result<Self> {
        if contact == ContactModel::SoftFinger && self.dim == Dim::Planar {
            return Err(problem_err!(
                "the soft-finger model is spatial: torsion about an in-plane normal has no planar twist"
            ));
        }
        if contact.needs_normals() {
            for (i, (r, &n)) in self.regions.iter().zip(&self.samples).enumerate() {
                if r.normals(n, self.dim == Dim::Planar)?.is_none() {
                    return Err(problem_err!(
                        "region {i} has no contact normals, which the {} contact model needs: \
                         give the region an explicit normal",
                        contact.name()
                    ));
                }
            }
        }
        self.contact = contact;
        Ok(self)
    }

    /// The contact model.
    pub fn contact(&self) -> ContactModel {
        self.contact
    }

    /// Samples of each finger: the sample count its region takes from the sampling parameter
    /// (a rectangle patch `n^2`, a point set all its points, ...).
    pub fn sample_counts(&self) -> Vec<usize> {
        self.regions
            .iter()
            .zip(&self.samples)
            .map(|(r, &n)| r.sample_count(n))
            .collect()
    }

    /// Planar or spatial.
    pub fn dim(&self) -> Dim {
        self.dim
    }

    /// The regions, one per finger.
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }

    /// The sampling parameter per finger, as given.
    pub fn samples(&self) -> &[usize] {
        &self.samples
    }

    /// Number of fingers.
    pub fn fingers(&self) -> usize {
        self.regions.len()
    }

    /// The uncertainty convention.
    pub fn uncertainty(&self) -> UncertaintyMode {
        self.uncertainty
    }

    /// Refuses sample counts whose per-sample arrays ([`BYTES_PER_SAMPLE`] per sample) would
    /// not fit in 80 % of the memory the system reports available.
    fn check_sample_memory(&self) -> Result<()> {
        let total: u128 = self.sample_counts().iter().map(|&n| n as u128).sum();
        let bytes = total * BYTES_PER_SAMPLE as u128;
        let limit = available_memory().map_or(u64::MAX, |m| m / 10 * 8);
        if bytes > limit as u128 {
            return Err(GraspError::ResourceLimit(format!(
                "samples {:?} give {total} samples, whose arrays need {:.3} GB, more than the \
                 {:.3} GB of memory available (80 % of MemAvailable); lower samples",
                self.samples,
                bytes as f64 / 1e9,
                limit as f64 / 1e9
            )));
        }
        Ok(())
    }

    /// Number of candidates, the product of the sample counts.
    ///
    /// # Errors
    /// [`GraspError::TooManyCandidates`] when the product overflows 64 bits.
    pub fn candidate_count(&self) -> Result<u64> {
        let mut total: u64 = 1;
        for n in self.sample_counts() {
            total = total.checked_mul(n as u64).ok_or_else(|| {
                GraspError::TooManyCandidates(format!(
                    "the product of the sample counts {:?} overflows 64 bits",
                    self.sample_counts()
                ))
            })?;
        }
        Ok(total)
    }
}

/// The memory the system reports available (`MemAvailable` of `/proc/meminfo`), bytes;
/// `None` where it cannot be read. The one reading of it, for every up-front memory check.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

fn strip(e: &GraspError) -> String {
    match e {
        GraspError::InvalidProblem(m) => m.clone(),
        other => other.to_string(),
    }
}

/// The weights `w_k` of the composite `I_G = min_k Itilde_k ^ w_k` (seed eq. 21).
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    weights: [f64; N_INDICES],
}

impl Task {
    /// A task from one weight per raw index. `w = 0` leaves the index out.
    ///
    /// # Errors
    /// [`GraspError::InvalidTask`] for a wrong count, a negative, NaN or infinite weight, or
    /// all weights zero.
    pub fn new(weights: &[f64]) -> Result<Self> {
        let w = check_weights(weights)?;
        if w.iter().all(|&v| v == 0.0) {
            return Err(GraspError::InvalidTask(
                "at least one weight must be positive".into(),
            ));
        }
        Ok(Task { weights: w })
    }

    /// The weights.
    pub fn weights(&self) -> &[f64; N_INDICES] {
        &self.weights
    }
}

/// The five index weights of a task: one per raw index, each finite and `>= 0`. The one
/// check of weights, shared by [`Task`] and the measured task of `crate::measures`.
///
/// # Errors
/// [`GraspError::InvalidTask`] for a wrong count or a negative, NaN or infinite weight.
pub fn check_weights(weights: &[f64]) -> Result<[f64; N_INDICES]> {
    if weights.len() != N_INDICES {
        return Err(GraspError::InvalidTask(format!(
            "weights must have {N_INDICES} values (one per index {}), got {}",
            crate::model::indices::INDEX_NAMES.join(", "),
            weights.len()
        )));
    }
    let mut w = [0.0; N_INDICES];
    for (k, (&v, slot)) in weights.iter().zip(w.iter_mut()).enumerate() {
        if !v.is_finite() || v < 0.0 {
            return Err(GraspError::InvalidTask(format!(
                "weight {k} ({}) must be finite and >= 0, got {v}",
                crate::model::indices::INDEX_NAMES[k]
            )));
        }
        *slot = v;
    }
    Ok(w)
}
