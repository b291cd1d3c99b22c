//! The Unimation PUMA 560, a 6-joint arm, as a [`SerialChain`] with the
//! kinematic and dynamic parameters of the Robotics Toolbox (P. Corke,
//! `roboticstoolbox-python` 1.5, `models.DH.Puma560`): standard DH with the
//! pedestal (`d_1 = 26.45 in`), link masses, centres of mass and inertias
//! of Armstrong, Khatib and Burdick (1986) as collected by Corke and
//! Armstrong-Helouvry (1994); gravity `[0, 0, -9.81]` m/s^2 along the base's
//! `-z`.
//!
//! The Toolbox models each joint's motor and gear: rotor inertia `J_m`, gear
//! ratio `G`, viscous friction `B` and Coulomb friction `Tc`, all measured
//! at the motor. They enter here as joint quantities, exactly as the
//! Toolbox's `rne` uses them: `armature = J_m G^2` and `viscous = B G^2`.
//! Coulomb friction is not part of the model (1) and is left out; the
//! reference fixtures are computed with the Toolbox model's `Tc` set to zero
//! (`tests/reference/puma560_reference.py`).
//!
//! ```
//! use controller_core::{puma560, Manipulator};
//! use nalgebra::SVector;
//! let arm = puma560::<f64>();
//! let d = arm.dynamics(&SVector::zeros(), &SVector::zeros());
//! // Joint 1 (vertical axis) carries no gravity torque.
//! assert!(d.g[0].abs() < 1e-12);
//! ```

use crate::serial_chain::{Link, SerialChain};
use crate::Real;

/// One row of the Toolbox's table: `d, a, alpha, m, r, I, Jm, G, B`.
struct Row {
    d: f64,
    a: f64,
    alpha: f64,
    m: f64,
    r: [f64; 3],
    i: [f64; 6],
    jm: f64,
    g: f64,
    b: f64,
}

const HALF_PI: f64 = core::f64::consts::FRAC_PI_2;
const INCH: f64 = 0.0254;

/// The Toolbox's `Puma560` link table (SI units).
const TABLE: [Row; 6] = [
    Row {
        d: 26.45 * INCH,
        a: 0.0,
        alpha: HALF_PI,
        m: 0.0,
        r: [0.0, 0.0, 0.0],
        i: [0.0, 0.35, 0.0, 0.0, 0.0, 0.0],
        jm: 200e-6,
        g: -62.6111,
        b: 1.48e-3,
    },
    Row {
        d: 0.0,
        a: 0.4318,
        alpha: 0.0,
        m: 17.4,
        r: [-0.3638, 0.006, 0.2275],
        i: [0.13, 0.524, 0.539, 0.0, 0.0, 0.0],
        jm: 200e-6,
        g: 107.815,
        b: 0.817e-3,
    },
    Row {
        d: 0.15005,
        a: 0.0203,
        alpha: -HALF_PI,
        m: 4.8,
        r: [-0.0203, -0.0141, 0.070],
        i: [0.066, 0.086, 0.0125, 0.0, 0.0, 0.0],
        jm: 200e-6,
        g: -53.7063,
        b: 1.38e-3,
    },
    Row {
        d: 0.4318,
        a: 0.0,
        alpha: HALF_PI,
        m: 0.82,
        r: [0.0, 0.019, 0.0],
        i: [1.8e-3, 1.3e-3, 1.8e-3, 0.0, 0.0, 0.0],
        jm: 33e-6,
        g: 76.0364,
        b: 71.2e-6,
    },
    Row {
        d: 0.0,
        a: 0.0,
        alpha: -HALF_PI,
        m: 0.34,
        r: [0.0, 0.0, 0.0],
        i: [0.3e-3, 0.4e-3, 0.3e-3, 0.0, 0.0, 0.0],
        jm: 33e-6,
        g: 71.923,
        b: 82.6e-6,
    },
    Row {
        d: 0.0,
        a: 0.0,
        alpha: 0.0,
        m: 0.09,
        r: [0.0, 0.0, 0.032],
        i: [0.15e-3, 0.15e-3, 0.04e-3, 0.0, 0.0, 0.0],
        jm: 33e-6,
        g: 76.686,
        b: 36.7e-6,
    },
];

/// The PUMA 560 link table (module docs), in `T`.
pub fn puma560_links<T: Real>() -> [Link<T>; 6] {
    TABLE.map(|row| Link {
        d: T::c(row.d),
        a: T::c(row.a),
        alpha: T::c(row.alpha),
        offset: T::zero(),
        mass: T::c(row.m),
        com: row.r.map(T::c),
        inertia: row.i.map(T::c),
        armature: T::c(row.jm * row.g * row.g),
        viscous: T::c(row.b * row.g * row.g),
    })
}

/// The PUMA 560 (module docs), with [`SerialChain::armature_bound`] as its
/// inertia lower bound (0.1707 kg m^2, joint 5's rotor).
pub fn puma560<T: Real>() -> SerialChain<T, 6> {
    let links = puma560_links::<T>();
    let bound = SerialChain::armature_bound(&links);
    let gravity = [T::zero(), T::zero(), T::c(-9.81)];
    // A fixed table, validated by the unit test below.
    SerialChain::new_unchecked(links, gravity, bound)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Manipulator;

    #[test]
    fn puma560_table_validates_in_both_scalars() {
        let links = puma560_links::<f64>();
        let bound = SerialChain::armature_bound(&links);
        assert!(SerialChain::new(links, [0.0, 0.0, -9.81], bound).is_ok());
        assert!(puma560::<f32>().validate().is_ok());
        // Joint 5's rotor, 33e-6 * 71.923^2.
        assert!((bound - 0.170_706).abs() < 1e-6, "{bound}");
    }
}
