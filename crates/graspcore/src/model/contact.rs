//! The contact models: which wrench components a fingertip transmits, hence the rows
//! each contact contributes to `G` and `B` (docs/model.md, "Contact models").

/// How a fingertip touches the object (docs/model.md, section 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ContactModel {
    /// Point contact with friction: `m = 2` planar, `3` spatial (the seed's model).
    #[default]
    PointFriction,
    /// Frictionless point contact: `m = 1`, the normal row `n^T G_i`. Needs normals.
    Frictionless,
    /// Soft finger (spatial): the three point-contact rows and `[0, 0, 0, n^T]` for torsion
    /// about the normal, `m = 4`. Needs normals.
    SoftFinger,
}

impl ContactModel {
    /// Whether the model needs each contact's normal.
    pub fn needs_normals(self) -> bool {
        self != ContactModel::PointFriction
    }

    /// The model's name as the Python layer spells it.
    pub fn name(self) -> &'static str {
        match self {
            ContactModel::PointFriction => "point_friction",
            ContactModel::Frictionless => "frictionless",
            ContactModel::SoftFinger => "soft_finger",
        }
    }
}
