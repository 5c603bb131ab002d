//! What a robot's joints are: name, kind, and so the unit of each coordinate.

use std::borrow::Cow;

/// How a joint moves, which fixes the units of its coordinate and effort.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation about an axis: position in rad, effort a torque in N m.
    Revolute,
    /// Translation along an axis: position in m, effort a force in N.
    Prismatic,
}

impl JointKind {
    /// Unit of the joint coordinate: `"rad"` or `"m"`.
    pub const fn position_unit(self) -> &'static str {
        match self {
            Self::Revolute => "rad",
            Self::Prismatic => "m",
        }
    }

    /// Unit of the joint velocity: `"rad/s"` or `"m/s"`.
    pub const fn velocity_unit(self) -> &'static str {
        match self {
            Self::Revolute => "rad/s",
            Self::Prismatic => "m/s",
        }
    }

    /// Unit of the generalized force on the joint: `"N m"` or `"N"`.
    pub const fn effort_unit(self) -> &'static str {
        match self {
            Self::Revolute => "N m",
            Self::Prismatic => "N",
        }
    }
}

/// One joint of a robot, in the order of the state vector `q`.
///
/// Simulators and tools read names and units from here (column names,
/// axis labels, error messages), so a robot is described in one place.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Joint {
    /// Name of the coordinate, e.g. `"psi"` or `"shoulder_pan"`.
    pub name: Cow<'static, str>,
    /// Revolute or prismatic.
    pub kind: JointKind,
}

impl Joint {
    /// A revolute joint with a static name (usable in `const` tables).
    pub const fn revolute(name: &'static str) -> Self {
        Self {
            name: Cow::Borrowed(name),
            kind: JointKind::Revolute,
        }
    }

    /// A prismatic joint with a static name (usable in `const` tables).
    pub const fn prismatic(name: &'static str) -> Self {
        Self {
            name: Cow::Borrowed(name),
            kind: JointKind::Prismatic,
        }
    }

    /// A joint with a name known at run time (e.g. read from a model file).
    pub fn new(name: impl Into<Cow<'static, str>>, kind: JointKind) -> Self {
        Self {
            name: name.into(),
            kind,
        }
    }

    /// The joint's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Unit of the coordinate (see [`JointKind::position_unit`]).
    pub const fn position_unit(&self) -> &'static str {
        self.kind.position_unit()
    }

    /// Unit of the generalized force (see [`JointKind::effort_unit`]).
    pub const fn effort_unit(&self) -> &'static str {
        self.kind.effort_unit()
    }
}
