//! The PUMA 560 model (`controller_core::puma560`) against the Robotics
//! Toolbox for Python's `models.DH.Puma560` (Coulomb friction zeroed; see
//! the script), at the 200 pseudo-random states of
//! `tests/reference/puma560.csv`: inertia `H`, Coriolis matrix `C`, the
//! velocity term `C q'` (the Toolbox's friction-free `rne` without gravity,
//! which never forms `C`), gravity `G`, the inverse dynamics `rne` and the
//! forward dynamics `accel`. Regenerate the fixture with
//! `python3 tests/reference/puma560_reference.py --out tests/reference/puma560.csv`
//! (needs `pip install roboticstoolbox-python`).

use controller_core::{puma560, Manipulator, SerialChain};
use e2e_tests::workspace_root;
use nalgebra::{SMatrix, SVector};

type V6 = SVector<f64, 6>;
type M6 = SMatrix<f64, 6, 6>;

/// One fixture row.
struct State {
    q: V6,
    dq: V6,
    ddq: V6,
    tau: V6,
    h: M6,
    c: M6,
    cdq: V6,
    g: V6,
    rne: V6,
    acc: V6,
}

fn states() -> Vec<State> {
    let path = workspace_root().join("tests/reference/puma560.csv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    assert!(lines.next().is_some_and(|h| h.starts_with("q_1,")));
    lines
        .map(|l| {
            let x: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            assert_eq!(x.len(), 4 * 6 + 2 * 36 + 4 * 6, "columns");
            let v = |k: usize| V6::from_column_slice(&x[6 * k..6 * k + 6]);
            // Row-major in the file.
            let m = |at: usize| M6::from_row_slice(&x[at..at + 36]);
            State {
                q: v(0),
                dq: v(1),
                ddq: v(2),
                tau: v(3),
                h: m(24),
                c: m(60),
                cdq: V6::from_column_slice(&x[96..102]),
                g: V6::from_column_slice(&x[102..108]),
                rne: V6::from_column_slice(&x[108..114]),
                acc: V6::from_column_slice(&x[114..120]),
            }
        })
        .collect()
}

/// Normwise relative error `max|x - y| / max|y|`.
fn rel<const R: usize, const C: usize>(x: &SMatrix<f64, R, C>, y: &SMatrix<f64, R, C>) -> f64 {
    (x - y).amax() / y.amax()
}

// Tolerance: 1e-9 normwise relative, per quantity and state (the error's
// largest entry over the reference's largest entry). Both sides compute in
// f64 by different algorithms (link frames and unit-velocity `rne`
// differences in the Toolbox; world-frame composites here), so they differ
// by rounding: ~1e-16 times the size of the terms that cancel, and for
// `accel` times the condition number of `H` (below 100 here). 1e-9 leaves
// room for that and still fails on any wrong parameter or term. Entrywise
// relative error is no measure here: entries such as `H_16` are products of
// `cos(pi/2) = 6e-17` and differ in their leading digit between two correct
// implementations.
const TOL: f64 = 1e-9;

#[test]
fn puma560_matches_robotics_toolbox_at_200_states() {
    let arm: SerialChain<f64, 6> = puma560();
    let states = states();
    assert_eq!(states.len(), 200);
    let mut worst = [0.0_f64; 7];
    for (k, s) in states.iter().enumerate() {
        let d = arm.dynamics(&s.q, &s.dq);
        let acc = arm.acceleration(&s.q, &s.dq, &s.tau).expect("H invertible");
        let errors = [
            rel(&d.h, &s.h),
            rel(&d.c, &s.c),
            rel(&(d.c * s.dq), &s.cdq),
            rel(&d.g, &s.g),
            rel(&arm.inverse_dynamics(&s.q, &s.dq, &s.ddq), &s.rne),
            rel(&(d.h * s.ddq + d.bias(&s.dq)), &s.rne),
            rel(&acc, &s.acc),
        ];
        for (w, e) in worst.iter_mut().zip(errors) {
            assert!(e <= TOL, "state {k}: relative errors {errors:?}");
            *w = w.max(e);
        }
    }
    println!(
        "max normwise relative error: H {:.1e}, C {:.1e}, C q' {:.1e}, G {:.1e}, \
         rne {:.1e}, H q'' + C q' + G + Fv q' {:.1e}, accel {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5], worst[6]
    );
}
