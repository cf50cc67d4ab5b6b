//! Turning a [`FigureSpec`] into pixels: one generic drawing routine for any plotters backend,
//! and the two encoders (SVG into a string, PNG into bytes).

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::PlotError;
use super::data::{decimals_for, finite_runs, fmt_tick, min_max, padded_range, widen_to};
use super::model::{Corner, FigureSpec, Panel};

/// Font family registered by [`super::ensure_font`].
pub(crate) const FAMILY: &str = "sans-serif";

/// Pixels reserved for the x tick labels and axis label.
const X_LABEL_AREA: u32 = 44;
/// Pixels reserved for the y tick labels and axis label.
const Y_LABEL_AREA: u32 = 74;
/// Margin around each chart.
const MARGIN: u32 = 8;
/// Height of a panel caption.
const CAPTION: u32 = 24;

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Height of one line of figure notes, px.
const NOTE_LINE: u32 = 20;

/// Draw `fig` onto `root` (any backend) and present it.
///
/// A legend entry (same label, colour and look) is drawn once per figure: in the first panel
/// that has it; later panels keep the line and leave the entry out of their legend.
pub(crate) fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &FigureSpec) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(draw_err)?;
    let body = root.titled(&fig.title, (FAMILY, 26).into_font().color(&BLACK)).map_err(draw_err)?;
    let body = if fig.notes.is_empty() {
        body
    } else {
        let (_, h) = body.dim_in_pixel();
        let foot = NOTE_LINE * fig.notes.len() as u32 + 6;
        let (panels, notes) = body.split_vertically(h.saturating_sub(foot));
        let style = TextStyle::from((FAMILY, 14).into_font()).color(&BLACK).pos(Pos::new(HPos::Left, VPos::Top));
        for (i, n) in fig.notes.iter().enumerate() {
            let y = 2 + i32::try_from(NOTE_LINE as usize * i).unwrap_or(0);
            notes
                .draw(&Text::new(n.as_str(), (i32::try_from(Y_LABEL_AREA / 2).unwrap_or(0), y), style.clone()))
                .map_err(draw_err)?;
        }
        panels
    };
    let cols = fig.cols.max(1);
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let areas = body.split_evenly((rows, cols));
    let mut seen: Vec<LegendKey> = Vec::new();
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        let p = without_seen_entries(panel, &mut seen);
        draw_panel(area, &p)?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

/// What makes two legend entries the same: kind, label, colour and stroke.
#[derive(Debug, Clone, PartialEq)]
struct LegendKey {
    kind: u8,
    label: String,
    color: (u8, u8, u8),
    stroke: (u32, u32, u32),
}

/// `panel` with the labels of entries already in `seen` blanked (and its own entries added to
/// `seen`); a label repeated within the panel is kept only on its first entry.
fn without_seen_entries(panel: &Panel, seen: &mut Vec<LegendKey>) -> Panel {
    let mut p = panel.clone();
    let mut keep = |key: LegendKey| -> bool {
        if key.label.is_empty() || seen.contains(&key) {
            false
        } else {
            seen.push(key);
            true
        }
    };
    for l in &mut p.lines {
        let k = LegendKey { kind: 0, label: l.label.clone(), color: rgb(l.color), stroke: l.stroke.parts() };
        if !keep(k) {
            l.label.clear();
        }
    }
    for b in &mut p.bands {
        let k = LegendKey { kind: 1, label: b.label.clone(), color: rgb(b.color), stroke: (0, 0, 0) };
        if !keep(k) {
            b.label.clear();
        }
    }
    for h in &mut p.hlines {
        let k = LegendKey { kind: 2, label: h.label.clone(), color: rgb(h.color), stroke: (u32::from(h.faint), 0, 0) };
        if !keep(k) {
            h.label.clear();
        }
    }
    p
}

fn rgb(c: RGBColor) -> (u8, u8, u8) {
    (c.0, c.1, c.2)
}

/// Cut a polyline to the rectangle `xr` x `yr` (Liang-Barsky on each segment): the pieces that
/// lie inside, in order.
fn clip_polyline(run: &[(f64, f64)], xr: (f64, f64), yr: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| p.0 >= xr.0 && p.0 <= xr.1 && p.1 >= yr.0 && p.1 <= yr.1;
    if run.iter().all(|&p| inside(p)) {
        return vec![run.to_vec()];
    }
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    if run.len() == 1 && inside(run[0]) {
        return vec![run.to_vec()];
    }
    for w in run.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        let mut visible = true;
        for (p, q) in [(-dx, a.0 - xr.0), (dx, xr.1 - a.0), (-dy, a.1 - yr.0), (dy, yr.1 - a.1)] {
            if p == 0.0 {
                if q < 0.0 {
                    visible = false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t0 > t1 {
            if cur.len() > 1 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            continue;
        }
        let pa = (a.0 + t0 * dx, a.1 + t0 * dy);
        let pb = (a.0 + t1 * dx, a.1 + t1 * dy);
        if cur.is_empty() || t0 > 0.0 {
            if cur.len() > 1 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            cur.push(pa);
        }
        cur.push(pb);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut cur));
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), PlotError> {
    if p.is_empty() {
        return draw_placeholder(area, p);
    }
    let sy = if p.flip_y { -1.0 } else { 1.0 };
    let xs = p.lines.iter().flat_map(|l| l.xs.iter()).chain(p.bands.iter().flat_map(|b| b.xs.iter())).copied();
    let mut xr = if p.tight_x {
        match min_max(xs.clone()) {
            Some((a, b)) if b - a > 1e-12 => (a, b),
            _ => padded_range(xs),
        }
    } else {
        padded_range(xs)
    };
    let mut yr = match p.y_range {
        Some((a, b)) if a.is_finite() && b.is_finite() && b > a => {
            if p.flip_y {
                (-b, -a)
            } else {
                (a, b)
            }
        }
        _ => {
            let ys = p
                .lines
                .iter()
                .flat_map(|l| l.ys.iter())
                .chain(p.bands.iter().flat_map(|b| b.lo.iter().chain(b.hi.iter())))
                .chain(p.hlines.iter().map(|h| &h.y))
                .map(|v| sy * v);
            padded_range(ys)
        }
    };
    if p.equal_aspect {
        let (w, h) = area.dim_in_pixel();
        let pw = f64::from(w.saturating_sub(Y_LABEL_AREA + 4 * MARGIN).max(10));
        let ph = f64::from(h.saturating_sub(X_LABEL_AREA + CAPTION + 2 * MARGIN).max(10));
        let scale = ((xr.1 - xr.0) / pw).max((yr.1 - yr.0) / ph);
        xr = widen_to(xr, scale * pw);
        yr = widen_to(yr, scale * ph);
    }
    let (w, h) = area.dim_in_pixel();
    let plot_w = f64::from(w.saturating_sub(Y_LABEL_AREA + 4 * MARGIN).max(10));
    let plot_h = f64::from(h.saturating_sub(X_LABEL_AREA + CAPTION + 2 * MARGIN).max(10));
    let corner = place_legend(p, sy, &mut xr, &mut yr, plot_w, plot_h);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FAMILY, 17))
        .margin(MARGIN)
        .margin_right(3 * MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(draw_err)?;
    let xd = decimals_for(xr.0, xr.1);
    let yd = decimals_for(yr.0, yr.1);
    let xf = move |v: &f64| fmt_tick(*v, xd);
    let yf = move |v: &f64| fmt_tick(sy * *v, yd);
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .x_labels(8)
        .y_labels(6)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 14))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .map_err(draw_err)?;

    let clamp_y = |v: f64| v.clamp(yr.0, yr.1);
    let mut labelled = false;
    for b in &p.bands {
        let n = b.xs.len().min(b.lo.len()).min(b.hi.len());
        let mut first = true;
        let mut start = 0;
        while start < n {
            let ok = |i: usize| b.xs[i].is_finite() && b.lo[i].is_finite() && b.hi[i].is_finite();
            while start < n && !ok(start) {
                start += 1;
            }
            let mut end = start;
            while end < n && ok(end) {
                end += 1;
            }
            if end > start {
                let mut pts: Vec<(f64, f64)> = (start..end).map(|i| (b.xs[i], clamp_y(sy * b.hi[i]))).collect();
                pts.extend((start..end).rev().map(|i| (b.xs[i], clamp_y(sy * b.lo[i]))));
                let fill = b.color.mix(0.22).filled();
                let s = chart.draw_series(std::iter::once(Polygon::new(pts, fill))).map_err(draw_err)?;
                if first && !b.label.is_empty() {
                    let c = b.color;
                    s.label(b.label.as_str())
                        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 26, y + 6)], c.mix(0.35).filled()));
                    labelled = true;
                }
                first = false;
            }
            start = end;
        }
    }
    for h in &p.hlines {
        let y = sy * h.y;
        if !(y >= yr.0 && y <= yr.1) {
            continue;
        }
        let s = if h.faint {
            let style = ShapeStyle { color: h.color.mix(0.45), filled: false, stroke_width: 2 };
            chart.draw_series(LineSeries::new(vec![(xr.0, y), (xr.1, y)], style)).map_err(draw_err)?
        } else {
            let style = ShapeStyle { color: h.color.to_rgba(), filled: false, stroke_width: 2 };
            chart.draw_series(DashedLineSeries::new(vec![(xr.0, y), (xr.1, y)], 9, 6, style)).map_err(draw_err)?
        };
        if !h.label.is_empty() {
            let (color, faint) = (h.color, h.faint);
            s.label(h.label.as_str()).legend(move |(x, y)| {
                let pts = vec![(x, y), (x + 26, y)];
                if faint {
                    PathElement::new(pts, ShapeStyle { color: color.mix(0.45), filled: false, stroke_width: 2 })
                        .into_dyn()
                } else {
                    DashedPathElement::new(
                        pts,
                        5,
                        3,
                        ShapeStyle { color: color.to_rgba(), filled: false, stroke_width: 2 },
                    )
                    .into_dyn()
                }
            });
            labelled = true;
        }
    }
    for l in &p.lines {
        let ys: Vec<f64> = l.ys.iter().map(|v| sy * v).collect();
        let (width, on, off) = l.stroke.parts();
        let style = ShapeStyle { color: l.color.to_rgba(), filled: false, stroke_width: width };
        let mut first = true;
        for run in finite_runs(&l.xs, &ys).iter().flat_map(|r| clip_polyline(r, xr, yr)) {
            let s = if on > 0 {
                chart.draw_series(DashedLineSeries::new(run, on, off, style)).map_err(draw_err)?
            } else {
                chart.draw_series(LineSeries::new(run, style)).map_err(draw_err)?
            };
            if first && !l.label.is_empty() {
                let legend_style = ShapeStyle { stroke_width: width.max(2), ..style };
                // the legend sample shows at least two periods of the pattern
                let (lon, loff) = ((on / 2).max(2), (off / 2).max(2));
                s.label(l.label.as_str()).legend(move |(x, y)| {
                    let pts = vec![(x, y), (x + 26, y)];
                    if on > 0 {
                        DashedPathElement::new(pts, lon, loff, legend_style).into_dyn()
                    } else {
                        PathElement::new(pts, legend_style).into_dyn()
                    }
                });
                labelled = true;
            }
            first = false;
        }
    }
    let event_font = TextStyle::from((FAMILY, 11).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
    for (k, v) in p.vlines.iter().enumerate() {
        if !(v.x >= xr.0 && v.x <= xr.1) {
            continue;
        }
        let style = ShapeStyle { color: v.color.to_rgba(), filled: false, stroke_width: 2 };
        chart.draw_series(DashedLineSeries::new(vec![(v.x, yr.1), (v.x, yr.0)], 6, 3, style)).map_err(draw_err)?;
        if !v.label.is_empty() {
            let dy = 3 + 14 * i32::try_from(k % 3).unwrap_or(0);
            let text =
                EmptyElement::at((v.x, yr.1)) + Text::new(v.label.clone(), (4, dy), event_font.clone().color(&v.color));
            chart.draw_series(std::iter::once(text)).map_err(draw_err)?;
        }
    }
    for m in &p.marks {
        let y = sy * m.y;
        if !(m.x >= xr.0 && m.x <= xr.1 && y >= yr.0 && y <= yr.1) {
            continue;
        }
        let (v, dy) = if m.below { (VPos::Top, 4) } else { (VPos::Bottom, -3) };
        let font = TextStyle::from((FAMILY, 11).into_font()).pos(Pos::new(HPos::Left, v)).color(&m.color);
        let text = EmptyElement::at((m.x, y)) + Text::new(m.text.clone(), (3, dy), font);
        chart.draw_series(std::iter::once(text)).map_err(draw_err)?;
    }
    if labelled {
        chart
            .configure_series_labels()
            .position(corner.position())
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font((FAMILY, 12))
            .legend_area_size(34)
            .margin(6)
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// Colour of the "no data" note.
const GREY_TEXT: RGBColor = RGBColor(128, 128, 128);

/// A panel without data: its caption and a framed "no data" note instead of empty axes.
fn draw_placeholder<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), PlotError> {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (i32::try_from(w).unwrap_or(0), i32::try_from(h).unwrap_or(0));
    let m = i32::try_from(MARGIN).unwrap_or(8);
    let top = i32::try_from(CAPTION).unwrap_or(24) + m;
    let caption = TextStyle::from((FAMILY, 17).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
    area.draw(&Text::new(p.title.as_str(), (w / 2, m), caption)).map_err(draw_err)?;
    let frame =
        [(i32::try_from(Y_LABEL_AREA).unwrap_or(0), top), (w - 3 * m, h - i32::try_from(X_LABEL_AREA).unwrap_or(0))];
    area.draw(&Rectangle::new(frame, BLACK.mix(0.25).stroke_width(1))).map_err(draw_err)?;
    let note = TextStyle::from((FAMILY, 16).into_font()).color(&GREY_TEXT).pos(Pos::new(HPos::Center, VPos::Center));
    area.draw(&Text::new("no data recorded", ((frame[0].0 + frame[1].0) / 2, (frame[0].1 + frame[1].1) / 2), note))
        .map_err(draw_err)?;
    Ok(())
}

/// Render `fig` as an SVG document.
pub(crate) fn render_svg(fig: &FigureSpec) -> Result<String, PlotError> {
    let mut s = String::with_capacity(256 * 1024);
    {
        let root = SVGBackend::with_string(&mut s, fig.size).into_drawing_area();
        draw_figure(root, fig)?;
    }
    Ok(s)
}

/// Render `fig` as PNG bytes, entirely in memory: drawn into an RGB buffer, then encoded (no
/// temporary file anywhere, so nothing in a shared folder can be raced or followed).
pub(crate) fn render_png(fig: &FigureSpec) -> Result<Vec<u8>, PlotError> {
    let (w, h) = fig.size;
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, fig.size).into_drawing_area();
        draw_figure(root, fig)?;
    }
    let mut png_bytes = Vec::new();
    let mut enc = png::Encoder::new(&mut png_bytes, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| PlotError::Draw(format!("PNG header: {e}")))?;
    writer.write_image_data(&rgb).map_err(|e| PlotError::Draw(format!("PNG data: {e}")))?;
    writer.finish().map_err(|e| PlotError::Draw(format!("PNG end: {e}")))?;
    Ok(png_bytes)
}

/// Choose the legend corner that covers the fewest data points; when every corner would cover
/// some, raise the top of the vertical range so that the legend sits above the data.
fn place_legend(p: &Panel, sy: f64, xr: &mut (f64, f64), yr: &mut (f64, f64), plot_w: f64, plot_h: f64) -> Corner {
    let labels: Vec<usize> = p
        .lines
        .iter()
        .map(|l| l.label.chars().count())
        .chain(p.bands.iter().map(|b| b.label.chars().count()))
        .chain(p.hlines.iter().map(|h| h.label.chars().count()))
        .filter(|&n| n > 0)
        .collect();
    if labels.is_empty() {
        return Corner::UpperRight;
    }
    let legend_h = (labels.len() as f64 * 15.0 + 16.0) / plot_h;
    let legend_w = (labels.iter().max().copied().unwrap_or(0) as f64 * 6.8 + 46.0) / plot_w;
    let (fx, fy) = (legend_w.min(1.0), legend_h.min(0.95));
    let norm = |x: f64, y: f64| ((x - xr.0) / (xr.1 - xr.0), (sy * y - yr.0) / (yr.1 - yr.0));
    let mut pts: Vec<(f64, f64)> = Vec::new();
    for l in &p.lines {
        pts.extend(l.xs.iter().zip(&l.ys).map(|(&x, &y)| norm(x, y)));
    }
    for b in &p.bands {
        pts.extend(b.xs.iter().zip(&b.hi).map(|(&x, &y)| norm(x, y)));
        pts.extend(b.xs.iter().zip(&b.lo).map(|(&x, &y)| norm(x, y)));
    }
    for h in &p.hlines {
        pts.extend((0..=40).map(|i| (f64::from(i) / 40.0, norm(xr.0, h.y).1)));
    }
    // event markers and their labels (at the top, about 7 px a character) are data too
    for (k, v) in p.vlines.iter().enumerate() {
        let u = (v.x - xr.0) / (xr.1 - xr.0);
        pts.extend((0..=20).map(|i| (u, f64::from(i) / 20.0)));
        let label_w = (v.label.chars().count() as f64 * 7.0 + 4.0) / plot_w;
        let label_v = 1.0 - (10.0 + 14.0 * (k % 3) as f64) / plot_h;
        pts.extend((0..=10).map(|i| (u + label_w * f64::from(i) / 10.0, label_v)));
    }
    // what lies outside the drawn range (a clipped band, an off-scale line) is not in the way
    pts.retain(|(u, v)| (-1e-9..=1.0 + 1e-9).contains(u) && (-1e-9..=1.0 + 1e-9).contains(v));
    let corners = [Corner::UpperRight, Corner::UpperLeft, Corner::LowerRight, Corner::LowerLeft];
    let count = |c: Corner| {
        pts.iter()
            .filter(|(u, v)| {
                let inx = match c {
                    Corner::UpperRight | Corner::LowerRight => *u >= 1.0 - fx,
                    Corner::UpperLeft | Corner::LowerLeft => *u <= fx,
                };
                let iny = match c {
                    Corner::UpperRight | Corner::UpperLeft => *v >= 1.0 - fy,
                    Corner::LowerRight | Corner::LowerLeft => *v <= fy,
                };
                inx && iny
            })
            .count()
    };
    let counts: Vec<usize> = corners.iter().map(|&c| count(c)).collect();
    if let Some(i) = counts.iter().position(|&n| n == 0) {
        return corners[i];
    }
    // Make room at the top, above the highest point under the better of the two upper corners.
    let top_under = |right: bool| {
        pts.iter()
            .filter(|(u, _)| if right { *u >= 1.0 - fx } else { *u <= fx })
            .map(|(_, v)| *v)
            .filter(|v| v.is_finite())
            .fold(0.0_f64, f64::max)
    };
    let (right, left) = (top_under(true), top_under(false));
    let (corner, v_top) = if right <= left { (Corner::UpperRight, right) } else { (Corner::UpperLeft, left) };
    let span = yr.1 - yr.0;
    let needed = (v_top + 0.02) * span / (1.0 - fy).max(0.3);
    if needed > span {
        yr.1 = yr.0 + needed;
    }
    corner
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_cuts_at_the_frame() {
        let r = (0.0, 1.0);
        // inside: unchanged
        assert_eq!(clip_polyline(&[(0.1, 0.1), (0.9, 0.9)], r, r), vec![vec![(0.1, 0.1), (0.9, 0.9)]]);
        // out through the top and back in: two pieces ending and starting on y = 1
        let pieces = clip_polyline(&[(0.0, 0.5), (0.25, 1.5), (0.5, 0.5)], r, r);
        assert_eq!(pieces.len(), 2, "{pieces:?}");
        assert!((pieces[0][1].1 - 1.0).abs() < 1e-12 && (pieces[1][0].1 - 1.0).abs() < 1e-12);
        // entirely outside: nothing
        assert!(clip_polyline(&[(0.0, 2.0), (1.0, 3.0)], r, r).is_empty());
    }
}
