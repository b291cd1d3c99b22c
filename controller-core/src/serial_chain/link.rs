//! One link of a [`SerialChain`](super::SerialChain): its table entry and
//! the validation of its parameters.

use nalgebra::Matrix3;

use crate::error::{check, ParamError};
use crate::Real;

/// One link of a [`SerialChain`](super::SerialChain): its standard Denavit-Hartenberg
/// parameters, its mass properties and its joint's rotor and friction.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Link<T> {
    /// Link offset `d` along `z_{i-1}` (m).
    pub d: T,
    /// Link length `a` along `x_i` (m).
    pub a: T,
    /// Link twist `alpha` about `x_i` (rad).
    pub alpha: T,
    /// Joint angle offset: `theta = q + offset` (rad).
    pub offset: T,
    /// Mass (kg), >= 0.
    pub mass: T,
    /// Centre of mass in frame `i` (m).
    pub com: [T; 3],
    /// Inertia tensor about the centre of mass in the axes of frame `i`,
    /// `[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]` (kg m^2; the Robotics Toolbox's
    /// order), positive semidefinite.
    pub inertia: [T; 6],
    /// Rotor inertia reflected to the joint, `J_m G^2` (kg m^2), >= 0.
    pub armature: T,
    /// Viscous friction at the joint, the diagonal entry of `Fv`
    /// (N m s/rad), >= 0.
    pub viscous: T,
}

impl<T: Real> Link<T> {
    /// The same link in another scalar type (rounded to nearest).
    pub fn cast<U: Real>(&self) -> Link<U> {
        let c = |x: T| U::c(x.to_f64());
        Link {
            d: c(self.d),
            a: c(self.a),
            alpha: c(self.alpha),
            offset: c(self.offset),
            mass: c(self.mass),
            com: self.com.map(c),
            inertia: self.inertia.map(c),
            armature: c(self.armature),
            viscous: c(self.viscous),
        }
    }

    /// The inertia tensor as a symmetric matrix.
    pub(super) fn inertia_matrix(&self) -> Matrix3<T> {
        let [xx, yy, zz, xy, yz, xz] = self.inertia;
        Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    }

    /// Checks the link's parameters; `names` are its field names.
    pub(super) fn validate(&self, names: &LinkNames) -> Result<(), ParamError> {
        let any = |field, x| check::open(field, x, f64::NEG_INFINITY, f64::INFINITY, "(-inf, inf)");
        any(names.d, self.d)?;
        any(names.a, self.a)?;
        any(names.alpha, self.alpha)?;
        any(names.offset, self.offset)?;
        check::non_negative(names.mass, self.mass)?;
        for x in self.com {
            any(names.com, x)?;
        }
        for x in self.inertia {
            any(names.inertia, x)?;
        }
        // Positive semidefinite: every principal minor >= 0 (the triangle
        // inequality is not required: the Toolbox's PUMA link 1 is
        // diag(0, 0.35, 0), its inertia about the joint axis only).
        let [xx, yy, zz, xy, yz, xz] = self.inertia.map(|x| x.to_f64());
        let minors = [
            xx,
            yy,
            zz,
            xx * yy - xy * xy,
            yy * zz - yz * yz,
            xx * zz - xz * xz,
            self.inertia_matrix().determinant().to_f64(),
        ];
        // Rounding of the minors: an exactly singular tensor may come out
        // at -1e-16 of its scale.
        let scale = xx.abs() + yy.abs() + zz.abs();
        let floor = -1e-12 * scale * scale * scale.max(1.0);
        if let Some(&m) = minors.iter().find(|&&m| m < floor) {
            return Err(ParamError::OutOfRange {
                field: names.inertia,
                value: m,
                range: "positive semidefinite (every principal minor >= 0)",
            });
        }
        check::non_negative(names.armature, self.armature)?;
        check::non_negative(names.viscous, self.viscous)?;
        Ok(())
    }
}

/// The field names of one link in a [`ParamError`].
pub(super) struct LinkNames {
    d: &'static str,
    a: &'static str,
    alpha: &'static str,
    offset: &'static str,
    mass: &'static str,
    com: &'static str,
    inertia: &'static str,
    armature: &'static str,
    viscous: &'static str,
}

macro_rules! link_names {
    ($($i:literal)*) => {
        [$(LinkNames {
            d: concat!("chain.links[", $i, "].d"),
            a: concat!("chain.links[", $i, "].a"),
            alpha: concat!("chain.links[", $i, "].alpha"),
            offset: concat!("chain.links[", $i, "].offset"),
            mass: concat!("chain.links[", $i, "].mass"),
            com: concat!("chain.links[", $i, "].com"),
            inertia: concat!("chain.links[", $i, "].inertia"),
            armature: concat!("chain.links[", $i, "].armature"),
            viscous: concat!("chain.links[", $i, "].viscous"),
        }),*]
    };
}

/// Field names of links 0..16; later links share [`LATER_LINK_NAMES`].
pub(super) const LINK_NAMES: [LinkNames; 16] = link_names!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15);
/// Field names of links 16 and later.
pub(super) const LATER_LINK_NAMES: LinkNames = LinkNames {
    d: "chain.links[>15].d",
    a: "chain.links[>15].a",
    alpha: "chain.links[>15].alpha",
    offset: "chain.links[>15].offset",
    mass: "chain.links[>15].mass",
    com: "chain.links[>15].com",
    inertia: "chain.links[>15].inertia",
    armature: "chain.links[>15].armature",
    viscous: "chain.links[>15].viscous",
};
