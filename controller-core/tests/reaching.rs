//! The digital law's always-on reaching term beyond the boundary layer,
//! bounded per joint by `reach_bound` (docs/math.md 4d item 6):
//! `x_r = (H / mu - I) (lambda + K1) s_out`, scaled so that no joint's share
//! exceeds `reach_bound`. Checked through the step's reported linear term,
//! against the same controller with the term off (`reach_bound = 0`).

use controller_core::{Controller, Manipulator, Ofastsmc, OfastsmcParams, Planar2Dof, StepInput};
use nalgebra::Vector2;

type Ofa = Ofastsmc<f64, Planar2Dof<f64>, 2>;

fn controller(reach_bound: f64) -> Ofa {
    let p = OfastsmcParams {
        reach_bound,
        ..OfastsmcParams::sampled()
    };
    Ofastsmc::new(p, Planar2Dof::default()).unwrap()
}

fn input(q: [f64; 2], dq: [f64; 2]) -> StepInput<f64, 2> {
    StepInput {
        t: 0.0,
        q: Vector2::from(q),
        dq: Vector2::from(dq),
        qd: Vector2::new(0.3, -0.2),
        dqd: Vector2::zeros(),
        ddqd: Vector2::zeros(),
        tau_applied: None,
    }
}

/// `(linear term with reach_bound, linear term without, s)` of one first
/// step (same gains `K(0)` in both).
fn linear_terms(
    reach_bound: f64,
    inp: &StepInput<f64, 2>,
) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
    let on = controller(reach_bound).step(inp);
    let off = controller(0.0).step(inp);
    assert_eq!(on.s, off.s);
    (on.terms.linear, off.terms.linear, on.s)
}

#[test]
fn reaching_term_is_zero_inside_the_boundary_layer() {
    // On the reference at rest, s = 0; and with |s| just inside phi = 0.05.
    for dq in [[0.0, 0.0], [0.04, -0.03]] {
        let (on, off, s) = linear_terms(5.0, &input([0.3, -0.2], dq));
        assert!(s.iter().all(|x| x.abs() <= 0.05), "{s:?}");
        assert_eq!(on, off);
    }
}

#[test]
fn reaching_term_pushes_along_h_over_mu_minus_i_within_its_bound() {
    let bound = 5.0;
    let q = [0.1, 0.4];
    let inp = input(q, [-1.0, 0.5]);
    let (on, off, s) = linear_terms(bound, &inp);
    let x = off - on; // the term is subtracted in the torque: linear = -(... + x)
                      // Far beyond the layer the unscaled term is tens of N m: it is scaled to
                      // the bound on the larger joint exactly (up to rounding), and below it on
                      // the other.
    let largest = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!((largest - bound).abs() < 1e-12, "{x:?}");
    // Its direction is (H / mu - I) s_out (the gains lambda + K1(0) are the
    // same on both joints at the first step).
    let c = controller(bound);
    let mu = c.design().mu;
    let h = Planar2Dof::<f64>::default().dynamics(&inp.q, &inp.dq).h;
    let phi = c.params().phi;
    let s_out = s.map(|v| v - v.clamp(-phi, phi));
    let dir = h * s_out / mu - s_out;
    let cross = x[0] * dir[1] - x[1] * dir[0];
    assert!(
        cross.abs() <= 1e-9 * x.norm() * dir.norm(),
        "{x:?} vs {dir:?}"
    );
    assert!(x.dot(&dir) > 0.0, "{x:?} vs {dir:?}");
    // It adds to the paper's (lambda + K1) s: H - mu I is positive
    // semi-definite, so x . s_out >= 0.
    assert!(x.dot(&s_out) >= 0.0);
}
