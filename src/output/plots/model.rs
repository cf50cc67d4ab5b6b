//! A backend-independent description of a figure: panels of lines, shaded bands and horizontal
//! reference lines. The figure builders fill it in; [`super::draw`] turns it into SVG or PNG.

use plotters::style::RGBColor;

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stroke {
    /// Solid line of this width (px).
    Solid(u32),
    /// Dashed line of this width (px).
    Dashed(u32),
}

/// One labelled polyline. Non-finite points split the line into separate pieces.
#[derive(Debug, Clone)]
pub(crate) struct Line {
    /// Legend entry.
    pub label: String,
    /// Horizontal coordinates.
    pub xs: Vec<f64>,
    /// Vertical coordinates.
    pub ys: Vec<f64>,
    /// Colour.
    pub color: RGBColor,
    /// Stroke.
    pub stroke: Stroke,
}

/// A shaded region between `lo` and `hi` over `xs`.
#[derive(Debug, Clone)]
pub(crate) struct Band {
    /// Legend entry.
    pub label: String,
    /// Horizontal coordinates.
    pub xs: Vec<f64>,
    /// Lower edge.
    pub lo: Vec<f64>,
    /// Upper edge.
    pub hi: Vec<f64>,
    /// Fill colour (drawn translucent).
    pub color: RGBColor,
}

/// A horizontal line across the whole panel at `y`.
#[derive(Debug, Clone)]
pub(crate) struct HLine {
    /// Legend entry.
    pub label: String,
    /// Height.
    pub y: f64,
    /// Colour.
    pub color: RGBColor,
}

/// One chart inside a figure.
#[derive(Debug, Clone, Default)]
pub(crate) struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// Horizontal axis label (with unit).
    pub x_label: String,
    /// Vertical axis label (with unit).
    pub y_label: String,
    /// Lines, drawn after the bands.
    pub lines: Vec<Line>,
    /// Shaded bands, drawn first.
    pub bands: Vec<Band>,
    /// Horizontal reference lines (dashed).
    pub hlines: Vec<HLine>,
    /// Plot `-y` and label the ticks with `y`, so that values increase downward (depth).
    pub flip_y: bool,
    /// Use the same scale (m per pixel) on both axes.
    pub equal_aspect: bool,
    /// Horizontal range exactly the data's (time axes) instead of padded.
    pub tight_x: bool,
}

/// A corner of the plotting area (legend placement).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) enum Corner {
    /// Top right.
    #[default]
    UpperRight,
    /// Top left.
    UpperLeft,
    /// Bottom right.
    LowerRight,
    /// Bottom left.
    LowerLeft,
}

impl Corner {
    /// The plotters equivalent.
    pub fn position(self) -> plotters::chart::SeriesLabelPosition {
        use plotters::chart::SeriesLabelPosition as P;
        match self {
            Corner::UpperRight => P::UpperRight,
            Corner::UpperLeft => P::UpperLeft,
            Corner::LowerRight => P::LowerRight,
            Corner::LowerLeft => P::LowerLeft,
        }
    }
}

impl Panel {
    /// `true` when the panel has nothing to draw.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty() && self.bands.is_empty()
    }
}

/// A figure: a grid of panels under one title.
#[derive(Debug, Clone)]
pub(crate) struct FigureSpec {
    /// File stem.
    pub name: String,
    /// Title drawn at the top.
    pub title: String,
    /// Grid columns (rows follow from the number of panels).
    pub cols: usize,
    /// Panels in row-major order.
    pub panels: Vec<Panel>,
    /// Pixel size of the whole figure.
    pub size: (u32, u32),
}

/// A categorical palette (Tableau 10), readable on white.
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour `i` of [`PALETTE`], cycling.
pub(crate) fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Near-black for the combined body / actual values.
pub(crate) const INK: RGBColor = RGBColor(20, 20, 20);
/// Red for ratings and desired values.
pub(crate) const ALERT: RGBColor = RGBColor(200, 30, 30);
