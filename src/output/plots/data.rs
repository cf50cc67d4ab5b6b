//! Data preparation for drawing: decimation that keeps extrema, padded finite ranges, tick
//! label formatting.

/// Reduce `(xs, ys)` to at most about `max_points` points by keeping, in each of
/// `max_points / 2` equal index buckets, the sample with the smallest and the one with the
/// largest `y` (in index order). Peaks and troughs therefore stay visible at any zoom the figure
/// offers. A bucket holding a non-finite `y` also emits a NaN so that gaps stay gaps.
pub(crate) fn decimate_minmax(xs: &[f64], ys: &[f64], max_points: usize) -> (Vec<f64>, Vec<f64>) {
    let n = xs.len().min(ys.len());
    let buckets = (max_points / 2).max(1);
    if n <= max_points.max(2) {
        return (xs[..n].to_vec(), ys[..n].to_vec());
    }
    let mut ox = Vec::with_capacity(2 * buckets + 2);
    let mut oy = Vec::with_capacity(2 * buckets + 2);
    for b in 0..buckets {
        let start = b * n / buckets;
        let end = ((b + 1) * n / buckets).max(start + 1).min(n);
        let (mut imin, mut imax) = (usize::MAX, usize::MAX);
        let mut gap = false;
        for i in start..end {
            let y = ys[i];
            if !y.is_finite() || !xs[i].is_finite() {
                gap = true;
                continue;
            }
            if imin == usize::MAX || y < ys[imin] {
                imin = i;
            }
            if imax == usize::MAX || y > ys[imax] {
                imax = i;
            }
        }
        if imin != usize::MAX {
            let (a, c) = if imin <= imax { (imin, imax) } else { (imax, imin) };
            ox.push(xs[a]);
            oy.push(ys[a]);
            if c != a {
                ox.push(xs[c]);
                oy.push(ys[c]);
            }
        }
        if gap {
            ox.push(f64::NAN);
            oy.push(f64::NAN);
        }
    }
    (ox, oy)
}

/// Thin a parametric curve (e.g. a path `x(t), y(t)`): keep a point when it is farther than
/// `frac` of the curve's bounding-box diagonal from the last kept one; the first and last finite
/// points are always kept. Non-finite points are dropped.
pub(crate) fn thin_path(xs: &[f64], ys: &[f64], frac: f64) -> (Vec<f64>, Vec<f64>) {
    let pts: Vec<(f64, f64)> =
        xs.iter().zip(ys).map(|(&x, &y)| (x, y)).filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
    if pts.len() <= 2 {
        return pts.into_iter().unzip();
    }
    let (x0, x1) = min_max(pts.iter().map(|p| p.0)).unwrap_or((0.0, 0.0));
    let (y0, y1) = min_max(pts.iter().map(|p| p.1)).unwrap_or((0.0, 0.0));
    let tol = frac * ((x1 - x0).hypot(y1 - y0));
    let mut out = vec![pts[0]];
    for &p in &pts[1..pts.len() - 1] {
        let last = out[out.len() - 1];
        if (p.0 - last.0).hypot(p.1 - last.1) > tol {
            out.push(p);
        }
    }
    out.push(pts[pts.len() - 1]);
    out.into_iter().unzip()
}

/// Smallest and largest finite value, if any.
pub(crate) fn min_max(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let mut r: Option<(f64, f64)> = None;
    for v in values.into_iter().filter(|v| v.is_finite()) {
        r = Some(match r {
            None => (v, v),
            Some((a, b)) => (a.min(v), b.max(v)),
        });
    }
    r
}

/// A drawable range around the finite values: 5% padding on each side; a single value or a
/// (numerically) constant series, whose span is below `1e-6 * max(|value|, 1)` (round-off such
/// as 1e-10 m of sway on a symmetric mission), gets a band of +-5% of its magnitude (at least
/// +-0.5), so tick labels stay readable; no finite value gives `[-1, 1]`. Never NaN, never empty.
pub(crate) fn padded_range(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    match min_max(values) {
        None => (-1.0, 1.0),
        Some((a, b)) => {
            let span = b - a;
            let mag = a.abs().max(b.abs());
            if !span.is_finite() || span <= 1e-6 * mag.max(1.0) {
                let pad = (0.05 * mag).max(0.5);
                let mid = 0.5 * (a + b);
                (mid - pad, mid + pad)
            } else {
                (a - 0.05 * span, b + 0.05 * span)
            }
        }
    }
}

/// Widen `(lo, hi)` symmetrically so that its span is at least `span`.
pub(crate) fn widen_to(range: (f64, f64), span: f64) -> (f64, f64) {
    let cur = range.1 - range.0;
    if cur >= span {
        return range;
    }
    let mid = 0.5 * (range.0 + range.1);
    (mid - 0.5 * span, mid + 0.5 * span)
}

/// Number of decimals that tick labels need on a range of this span (about 5 ticks).
pub(crate) fn decimals_for(lo: f64, hi: f64) -> usize {
    let step = ((hi - lo).abs() / 5.0).max(1e-12);
    let d = -step.log10().floor();
    if d <= 0.0 { 0 } else { (d as usize).min(8) }
}

/// Format a tick value with `decimals` decimals, without a "-0".
pub(crate) fn fmt_tick(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') { s[1..].to_string() } else { s }
}

/// Maximal runs of consecutive finite points.
pub(crate) fn finite_runs(xs: &[f64], ys: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for (&x, &y) in xs.iter().zip(ys) {
        if x.is_finite() && y.is_finite() {
            cur.push((x, y));
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_never_nan_or_empty() {
        assert_eq!(padded_range([]), (-1.0, 1.0));
        assert_eq!(padded_range([f64::NAN]), (-1.0, 1.0));
        let (a, b) = padded_range([3.0, 3.0]);
        assert!(a < 3.0 && b > 3.0);
        let (a, b) = padded_range([0.0, 0.0]);
        assert!(a < 0.0 && b > 0.0);
        let (a, b) = padded_range([1.0, 2.0, f64::INFINITY]);
        assert!((a - 0.95).abs() < 1e-12 && (b - 2.05).abs() < 1e-12);
    }

    #[test]
    fn decimation_keeps_extrema() {
        let xs: Vec<f64> = (0..5000).map(f64::from).collect();
        let mut ys = vec![0.0; 5000];
        ys[1234] = 10.0;
        ys[4321] = -7.0;
        let (dx, dy) = decimate_minmax(&xs, &ys, 400);
        assert!(dx.len() <= 402);
        assert!(dy.contains(&10.0) && dy.contains(&-7.0));
        assert!(dx.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn tick_format() {
        assert_eq!(fmt_tick(-0.0001, 2), "0.00");
        assert_eq!(decimals_for(0.0, 100.0), 0);
        assert_eq!(decimals_for(0.0, 1.0), 1);
    }
}
