//! OFASTSMC: observer-based finite-time adaptive reinforced super-twisting
//! sliding mode control, paper (4)-(9), as fixed by SPEC section 4.
//!
//! Per joint `i`, at the sample `t_k` (all operations element-wise):
//!
//! ```text
//! e1 = q - qd,  e2 = q' - qd'                                          (4)
//! p1 = 1 / (1 + kappa1 exp(-|q'|)),  p2 = 1 / (1 + kappa2 exp(-|qd''|)) (6)
//! s  = e2 + alpha1 sig^p1(e1) + alpha2 sig^p2(e1)                       (5)
//! tau_hat = lambda0 (s - s_prev) / Ts     (paper observer)              (7)
//! u  = -lambda s - K1 s - K2 |s|^rho sat(s/phi) - tau_hat + u_eq        (9)
//! K1 += Ts gamma1 |s|,  K2 += Ts gamma2 |s|^rho, clamped to [K(0), K_max] (8)
//! ```
//!
//! with two equivalent controls `u_eq` ([`ControlLaw`]):
//!
//! - `Paper`, exactly as printed: `u_eq = C q' + G + Fv q' - H qd''`;
//! - `Corrected`, the one that makes (20)-(22) hold:
//!   `u_eq = C q' + G + Fv q' + H (qd'' - Psi)`, with
//!   `Psi = (alpha1 p1 |e1|^(p1-1) + alpha2 p2 |e1|^(p2-1)) e2`, where the
//!   negative powers use `max(|e1|, eps)` and each `Psi_i` is clamped to
//!   `[-psi_max, psi_max]`.
//!
//! The gains used at step k are those before the update (8) of step k.
//! On the first step `s_prev = s`, so the first estimate is zero.
//!
//! Departures from the paper, all documented in `docs/math.md`: the misprints
//! above; `sign` replaced by `sat(s/phi)` (the paper says so in words); the
//! gains are clamped to `K_max` (the paper speaks of "gain limits" without a
//! value); an optional adaptation dead-zone (off by default); an optional
//! torque limit, off in the paper scenario; for the digital law, where the
//! sampled-loop cap on `K1` falls below `K1(0)`, a reaching term beyond the
//! boundary layer weighted by `H / mu`, and the same term at the whole gain,
//! always on, each joint's share within what (9)'s own reaching torque
//! leaves of `reach_bound` (`docs/math.md` 4d item 6). While a
//! joint's torque is clipped by the limit, that joint's gains are not
//! adapted: the surface error then comes from the actuator's limit, not from
//! a lack of gain, and adapting would wind the gains up to `K_max` for
//! nothing (the usual anti-windup choice).

mod design;
mod estimation;
mod instance;
mod params;
mod state;
mod step;

pub use design::{Design, DELTA_FLOOR};
pub use instance::Ofastsmc;
pub use params::{ControlLaw, ObserverKind, OfastsmcParams};
pub use state::{OfastsmcState, StateEstimate, Takeover};
