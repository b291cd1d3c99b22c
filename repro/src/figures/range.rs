//! Axis ranges of a panel: the finite bounds of data, the robust
//! percentile range, clipping of polylines to a band, tick labels.
//! Non-finite samples are left out of every range.

/// Percentiles kept by [`Fit::Robust`].
pub(super) const ROBUST: (f64, f64) = (0.005, 0.995);

/// How the y range of a panel is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Fit {
    /// All finite values.
    All,
    /// The [`ROBUST`] percentile range when the extremes lie far outside it.
    Robust,
    /// A given range, chosen by [`Panel::zoom`].
    Fixed(f64, f64),
}

/// Smallest and largest finite value, `None` if there is none.
pub(super) fn finite_bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Widens a range by 5 % (or to a unit span if it is empty).
pub(super) fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
    let span = hi - lo;
    if span > f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        (lo - 0.05 * span, hi + 0.05 * span)
    } else {
        let half = (0.1 * lo.abs()).max(1e-3);
        (lo - half, hi + half)
    }
}

/// The [`ROBUST`] percentiles of the finite values, `None` if there is none.
pub(super) fn percentiles(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let mut finite: Vec<f64> = values.filter(|v| v.is_finite()).collect();
    if finite.is_empty() {
        return None;
    }
    finite.sort_unstable_by(f64::total_cmp);
    let at = |p: f64| finite[((finite.len() - 1) as f64 * p).round() as usize];
    Some((at(ROBUST.0), at(ROBUST.1)))
}

/// The y range of values under a fit, and whether a robust fit clips some.
pub(super) fn y_range(values: &[f64], guides: &[f64], fit: Fit) -> ((f64, f64), bool) {
    let Some(all) = finite_bounds(values.iter().copied()) else {
        let range = finite_bounds(guides.iter().copied()).unwrap_or((-1.0, 1.0));
        return (padded(range), false);
    };
    let (range, clipped) = match fit {
        Fit::All => (all, false),
        Fit::Fixed(lo, hi) => ((lo, hi), false),
        Fit::Robust => match percentiles(values.iter().copied()) {
            Some((lo, hi))
                if hi > lo && (all.0 < lo - 0.1 * (hi - lo) || all.1 > hi + 0.1 * (hi - lo)) =>
            {
                ((lo, hi), true)
            }
            _ => (all, false),
        },
    };
    let range = guides
        .iter()
        .fold(range, |(lo, hi), &g| (lo.min(g), hi.max(g)));
    (padded(range), clipped)
}

/// The polylines of `points` inside `lo <= y <= hi`: broken at non-finite
/// points and cut where a segment leaves the band (a lone point is not drawn).
pub(super) fn clip_polylines(points: &[(f64, f64)], (lo, hi): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let finite = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut out = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        // Parameter interval [t0, t1] of the segment a-b inside the band.
        let dy = b.1 - a.1;
        let (t0, t1) = if !finite(a) || !finite(b) {
            (1.0, 0.0)
        } else if dy == 0.0 {
            if (lo..=hi).contains(&a.1) {
                (0.0, 1.0)
            } else {
                (1.0, 0.0)
            }
        } else {
            let (ta, tb) = ((lo - a.1) / dy, (hi - a.1) / dy);
            (ta.min(tb).max(0.0), ta.max(tb).min(1.0))
        };
        if t0 > t1 {
            if current.len() > 1 {
                out.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * dy);
        let start = if t0 == 0.0 { a } else { at(t0) };
        if current.last() != Some(&start) {
            if current.len() > 1 {
                out.push(std::mem::take(&mut current));
            }
            current.clear();
            current.push(start);
        }
        current.push(if t1 == 1.0 { b } else { at(t1) });
    }
    if current.len() > 1 {
        out.push(current);
    }
    out
}

/// A linear tick label for ticks about `step` apart: as many decimals as
/// the step needs, exponent form for very large or small magnitudes, and
/// never `-0`.
pub(super) fn tick_label(v: f64, step: f64) -> String {
    let v = if v.abs() < 1e-9 * step.abs() { 0.0 } else { v };
    let magnitude = v.abs().max(step.abs());
    if !(1e-3..1e5).contains(&magnitude) {
        return if v == 0.0 {
            "0".into()
        } else {
            format!("{v:.1e}")
        };
    }
    let decimals = (-step.abs().log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{:.decimals$}", v + 0.0)
}
