//! The digital law's always-on reaching push beyond the boundary layer
//! (docs/math.md 4d item 6): `x_r = (H / mu - I) (lambda + K1) s_out`, scaled
//! so that no joint's share exceeds its room
//! `max(0, reach_bound - (lambda + K1) |s_i|) min(1, max_j |s_out,j| / phi)`.
//! Checked through the step's reported linear term, against the same
//! controller with the term off (`reach_bound = 0`).

use controller_core::{Controller, Manipulator, Ofastsmc, OfastsmcParams, Planar2Dof, StepInput};
use nalgebra::Vector2;

type Ofa = Ofastsmc<f64, Planar2Dof<f64>, 2>;

/// The default `reach_bound` (N m).
const BOUND: f64 = 30.0;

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

/// `(x, s, lambda + K1)` of one first step: the push `x` is the difference
/// of the linear terms without and with it (same gains `K(0)` in both; the
/// term is subtracted in the torque, linear = -(... + x)).
fn push(inp: &StepInput<f64, 2>) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
    let on = controller(BOUND).step(inp);
    let off = controller(0.0).step(inp);
    assert_eq!(on.s, off.s);
    let gain = on.gain1.add_scalar(controller(BOUND).params().lambda);
    (off.terms.linear - on.terms.linear, on.s, gain)
}

/// The room of each joint, from the formula of the module docs.
fn room(s: &Vector2<f64>, gain: &Vector2<f64>, phi: f64) -> Vector2<f64> {
    let out = s.map(|v| v - v.clamp(-phi, phi));
    let ramp = (out.amax() / phi).min(1.0);
    gain.zip_map(s, |g, v| (BOUND - g * v.abs()).max(0.0) * ramp)
}

#[test]
fn reaching_push_is_zero_inside_the_boundary_layer() {
    // On the reference at rest, s = 0; and with |s| just inside phi = 0.05.
    for dq in [[0.0, 0.0], [0.04, -0.03]] {
        let (x, s, _) = push(&input([0.3, -0.2], dq));
        assert!(s.iter().all(|v| v.abs() <= 0.05), "{s:?}");
        assert_eq!(x, Vector2::zeros());
    }
}

#[test]
fn reaching_push_is_zero_where_the_papers_term_already_asks_the_bound() {
    // Far from the surface, (lambda + K1) |s_2| is about 100 N m > 30 N m.
    let (x, s, gain) = push(&input([0.1, 0.4], [-1.0, 0.5]));
    assert!(gain.component_mul(&s).amax() > BOUND, "{s:?}");
    assert_eq!(x, Vector2::zeros());
}

#[test]
fn reaching_push_fills_the_room_along_h_over_mu_minus_i() {
    // On the reference (e1 = 0, so s = e2 = q'): beyond the layer with (9)'s
    // term below the bound, and 0.01 rad/s beyond it, where the ramp is 0.2.
    let phi = controller(BOUND).params().phi;
    for dq in [[0.3, -0.1], [0.06, 0.0]] {
        let inp = input([0.3, -0.2], dq);
        let (x, s, gain) = push(&inp);
        let r = room(&s, &gain, phi);
        // The unscaled push is tens to hundreds of N m: it is scaled so that
        // one joint's share is its room exactly (up to rounding), the other's
        // within its room.
        let binding = x.zip_map(&r, |v, b| v.abs() / b).max();
        assert!((binding - 1.0).abs() < 1e-12, "{x:?} vs room {r:?}");
        // Its direction is (H / mu - I) s_out (the gains lambda + K1(0) are
        // the same on both joints at the first step).
        let mu = controller(BOUND).design().mu;
        let h = Planar2Dof::<f64>::default().dynamics(&inp.q, &inp.dq).h;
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
}
