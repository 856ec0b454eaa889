//! Charts a reader understands on their own: a title, axis titles with units, tick
//! labels (powers of ten on log axes) and a legend, drawn with plotters from one
//! description twice: as SVG, whose text stays text, and as PNG, whose text is drawn
//! with the embedded DejaVu Sans (`assets/fonts/`, under the Bitstream Vera licence
//! beside it), so that nothing depends on the fonts a machine has.

use image::RgbImage;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixels, both formats.
pub const WIDTH: u32 = 720;
pub const HEIGHT: u32 = 480;

/// The family every chart's text names (registered from the embedded font).
pub const FONT: &str = "sans-serif";

static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Series colours, in order (the tab10 palette's first four).
pub const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

/// A chart in both formats.
pub struct Chart {
    pub svg: String,
    pub png: RgbImage,
}

/// What a chart shows.
pub enum Spec<'a> {
    /// Bars of `(mean, standard deviation)` from zero, one per label, with error bars.
    Bars {
        title: &'a str,
        x_title: &'a str,
        y_title: &'a str,
        labels: &'a [String],
        bars: &'a [(f64, f64)],
    },
    /// Named series of `(x, y)` points, lines through them, on log-log axes; points
    /// that are not positive are left out.
    LogLog {
        title: &'a str,
        x_title: &'a str,
        y_title: &'a str,
        series: &'a [(String, Vec<(f64, f64)>)],
    },
    /// A histogram of `values` (the finite ones) in `bins` equal bins.
    Histogram {
        title: &'a str,
        x_title: &'a str,
        values: &'a [f64],
        bins: usize,
    },
    /// A heat map of `values` (log-densities; `cells` x `cells`, row-major, rows from
    /// `lo.1` up) over the rectangle `lo`..`hi`, coloured by viridis from `log_tau - 4`
    /// to the largest value, with the contour at `log_tau` in white and `points` as
    /// dots.
    Density {
        title: &'a str,
        x_title: &'a str,
        y_title: &'a str,
        lo: (f64, f64),
        hi: (f64, f64),
        cells: usize,
        values: &'a [f64],
        log_tau: f64,
        points: &'a [(f64, f64)],
    },
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES)
            .unwrap_or_else(|_| panic!("the embedded font is a valid TrueType font (tests/render.rs)"));
    });
}

/// Draws `spec` as SVG and as PNG, [`WIDTH`] x [`HEIGHT`].
pub fn chart(spec: &Spec) -> Chart {
    chart_sized(spec, WIDTH, HEIGHT)
}

/// Draws `spec` as SVG and as PNG, `width` x `height` pixels.
pub fn chart_sized(spec: &Spec, width: u32, height: u32) -> Chart {
    register_font();
    let mut svg = String::new();
    draw(
        &SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area(),
        spec,
    )
    .expect("drawing into a string cannot fail");
    let mut pixels = vec![0u8; (width * height * 3) as usize];
    draw(
        &BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area(),
        spec,
    )
    .expect("drawing into a buffer cannot fail");
    let png = RgbImage::from_raw(width, height, pixels).expect("the buffer is width x height x 3");
    Chart { svg, png }
}

/// Viridis, by a few of its control points.
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [[f64; 3]; 6] = [
        [68.0, 1.0, 84.0],
        [65.0, 68.0, 135.0],
        [42.0, 120.0, 142.0],
        [34.0, 168.0, 132.0],
        [122.0, 209.0, 81.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } * (STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f64;
    let c = |k: usize| (STOPS[i][k] + f * (STOPS[i + 1][k] - STOPS[i][k])) as u8;
    RGBColor(c(0), c(1), c(2))
}

/// The level-`level` contour of a grid of values at cell centres, by marching
/// squares: line segments in grid units (x, y; cell centres at integers).
pub fn contour(values: &[f64], n: usize, level: f64) -> Vec<[(f64, f64); 2]> {
    let v = |x: usize, y: usize| values[y * n + x] - level;
    let mut out = Vec::new();
    for y in 0..n.saturating_sub(1) {
        for x in 0..n.saturating_sub(1) {
            // Corners counter-clockwise from (x, y); each edge where the sign changes
            // gets the crossing point, and crossings pair up in order around the square.
            let corners = [(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)];
            let mut cross = Vec::with_capacity(4);
            for k in 0..4 {
                let (a, b) = (corners[k], corners[(k + 1) % 4]);
                let (va, vb) = (v(a.0, a.1), v(b.0, b.1));
                if (va >= 0.0) != (vb >= 0.0) {
                    let t = va / (va - vb);
                    cross.push((
                        a.0 as f64 + t * (b.0 as f64 - a.0 as f64),
                        a.1 as f64 + t * (b.1 as f64 - a.1 as f64),
                    ));
                }
            }
            for pair in cross.chunks_exact(2) {
                out.push([pair[0], pair[1]]);
            }
        }
    }
    out
}

/// A number as a tick label: plain, without trailing zeros.
fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e7).contains(&a) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}

/// The decade range `[10^floor, 10^ceil]` around positive values (one decade at least).
fn decades(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| *v > 0.0 && v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (1.0, 10.0);
    }
    let (a, b) = (lo.log10().floor(), hi.log10().ceil());
    // A hair wider, so that the end decades' ticks are inside and labelled.
    (
        0.999 * 10f64.powf(a),
        1.001 * 10f64.powf(if b > a { b } else { a + 1.0 }),
    )
}

/// Numeric axes with their titles and plain tick labels, with or without grid lines.
fn numeric_axes<'a, DB, X, Y>(
    c: &mut ChartContext<'a, DB, plotters::coord::cartesian::Cartesian2d<X, Y>>,
    x_title: &str,
    y_title: &str,
    grid: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    X: plotters::coord::ranged1d::Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let mut mesh = c.configure_mesh();
    if !grid {
        mesh.disable_mesh();
    }
    mesh.x_desc(x_title)
        .y_desc(y_title)
        .axis_desc_style((FONT, 16.0).into_font())
        .label_style((FONT, 14.0).into_font())
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
}

/// The legend of a chart's labelled series, in a box at `position`.
fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    c: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    c.configure_series_labels()
        .position(position)
        .label_font((FONT, 14.0).into_font())
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, spec: &Spec) -> Result<(), String> {
    root.fill(&WHITE).map_err(|x| x.to_string())?;
    match spec {
        Spec::Bars { .. } => bars(root, spec),
        Spec::LogLog { .. } => log_log(root, spec),
        Spec::Histogram { .. } => histogram(root, spec),
        Spec::Density { .. } => density(root, spec),
    }?;
    root.present().map_err(|x| x.to_string())
}

/// A bar chart with error bars ([`Spec::Bars`]).
fn bars<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, spec: &Spec) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let text = |size: f64| (FONT, size).into_font();
    let Spec::Bars {
        title,
        x_title,
        y_title,
        labels,
        bars,
    } = spec
    else {
        return Err("not a Bars chart".into());
    };
    let n = bars.len().max(1) as i32;
    let top = bars.iter().map(|(m, s)| m + s).fold(1e-9, f64::max) * 1.4;
    let mut c = ChartBuilder::on(root)
        .caption(*title, text(22.0))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d((0..n - 1).into_segmented(), 0.0..top)
        .map_err(e)?;
    c.configure_mesh()
        .disable_x_mesh()
        .x_desc(*x_title)
        .y_desc(*y_title)
        .axis_desc_style(text(16.0))
        .label_style(text(14.0))
        .x_label_formatter(&|v| match v {
            SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => labels.get(*i as usize).cloned().unwrap_or_default(),
            SegmentValue::Last => String::new(),
        })
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(e)?;
    for (i, &(mean, sd)) in bars.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let i = i as i32;
        let name = labels.get(i as usize).cloned().unwrap_or_default();
        let mut bar = Rectangle::new(
            [(SegmentValue::Exact(i), 0.0), (SegmentValue::Exact(i + 1), mean)],
            colour.filled(),
        );
        bar.set_margin(0, 0, 30, 30);
        c.draw_series(std::iter::once(bar))
            .map_err(e)?
            .label(format!("{name}: {mean:.1} ± {sd:.1}"))
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 12, y + 6)], colour.filled()));
        let centre = SegmentValue::CenterOf(i);
        c.draw_series(std::iter::once(PathElement::new(
            vec![(centre.clone(), (mean - sd).max(0.0)), (centre, mean + sd)],
            BLACK.stroke_width(2),
        )))
        .map_err(e)?;
    }
    legend(&mut c, SeriesLabelPosition::UpperRight).map_err(e)?;
    Ok(())
}

/// Series on log-log axes ([`Spec::LogLog`]).
fn log_log<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, spec: &Spec) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let text = |size: f64| (FONT, size).into_font();
    let Spec::LogLog {
        title,
        x_title,
        y_title,
        series,
    } = spec
    else {
        return Err("not a LogLog chart".into());
    };
    let points = || series.iter().flat_map(|(_, s)| s.iter().copied());
    let (x0, x1) = decades(points().map(|p| p.0));
    let (y0, y1) = decades(points().map(|p| p.1));
    let mut c = ChartBuilder::on(root)
        .caption(*title, text(22.0))
        .margin(16)
        .margin_right(44)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(e)?;
    numeric_axes(&mut c, x_title, y_title, true).map_err(e)?;
    for (k, (name, s)) in series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let s: Vec<(f64, f64)> = s.iter().copied().filter(|p| p.0 > 0.0 && p.1 > 0.0).collect();
        c.draw_series(LineSeries::new(s.clone(), colour.stroke_width(3)))
            .map_err(e)?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(3)));
        c.draw_series(s.into_iter().map(|p| Circle::new(p, 5, colour.filled())))
            .map_err(e)?;
    }
    legend(&mut c, SeriesLabelPosition::UpperLeft).map_err(e)?;
    Ok(())
}

/// A histogram ([`Spec::Histogram`]).
fn histogram<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, spec: &Spec) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let text = |size: f64| (FONT, size).into_font();
    let Spec::Histogram {
        title,
        x_title,
        values,
        bins,
    } = spec
    else {
        return Err("not a Histogram chart".into());
    };
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let bins = (*bins).max(1);
    let (mut lo, mut hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    // A span too wide to draw (values near the largest floats): none.
    if !(hi - lo).is_finite() {
        (lo, hi) = (0.0, 1.0);
        v.clear();
    }
    if hi - lo < 1e-12 * lo.abs().max(1.0) {
        let pad = 0.5 * lo.abs().max(1e-9);
        (lo, hi) = (lo - pad, hi + pad);
    }
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0usize; bins];
    for x in &v {
        counts[(((x - lo) / width) as usize).min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.15;
    let mut c = ChartBuilder::on(root)
        .caption(*title, text(20.0))
        .margin(16)
        .margin_right(30)
        .x_label_area_size(48)
        .y_label_area_size(56)
        .build_cartesian_2d(lo..hi, 0.0..top)
        .map_err(e)?;
    numeric_axes(&mut c, x_title, "grasps", true).map_err(e)?;
    c.draw_series(counts.iter().enumerate().map(|(k, &n)| {
        let mut bar = Rectangle::new(
            [(lo + k as f64 * width, 0.0), (lo + (k + 1) as f64 * width, n as f64)],
            COLOURS[0].filled(),
        );
        bar.set_margin(0, 0, 1, 1);
        bar
    }))
    .map_err(e)?
    .label(format!("{} grasps in {bins} bins", v.len()))
    .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 12, y + 6)], COLOURS[0].filled()));
    legend(&mut c, SeriesLabelPosition::UpperRight).map_err(e)?;
    Ok(())
}

/// A heat map with its contour and points ([`Spec::Density`]).
fn density<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, spec: &Spec) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let text = |size: f64| (FONT, size).into_font();
    let Spec::Density {
        title,
        x_title,
        y_title,
        lo,
        hi,
        cells,
        values,
        log_tau,
        points,
    } = spec
    else {
        return Err("not a Density chart".into());
    };
    let n = *cells;
    let mut c = ChartBuilder::on(root)
        .caption(*title, text(20.0))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(lo.0..hi.0, lo.1..hi.1)
        .map_err(e)?;
    let (dx, dy) = ((hi.0 - lo.0) / n as f64, (hi.1 - lo.1) / n as f64);
    let top = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let bottom = log_tau - 4.0;
    c.draw_series((0..n * n).map(|i| {
        let (x, y) = ((i % n) as f64, (i / n) as f64);
        Rectangle::new(
            [
                (lo.0 + x * dx, lo.1 + y * dy),
                (lo.0 + (x + 1.0) * dx, lo.1 + (y + 1.0) * dy),
            ],
            viridis((values[i] - bottom) / (top - bottom)).filled(),
        )
    }))
    .map_err(e)?;
    numeric_axes(&mut c, x_title, y_title, false).map_err(e)?;
    // Grid units (cell centres) to the plane.
    let at = |(x, y): (f64, f64)| (lo.0 + (x + 0.5) * dx, lo.1 + (y + 0.5) * dy);
    c.draw_series(
        contour(values, n, *log_tau)
            .into_iter()
            .map(|[a, b]| PathElement::new(vec![at(a), at(b)], WHITE.stroke_width(2))),
    )
    .map_err(e)?
    .label("log-density = log tau (natural inside)")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], RGBColor(150, 150, 150).stroke_width(3)));
    c.draw_series(points.iter().map(|&p| Circle::new(p, 2, RGBColor(20, 20, 20).filled())))
        .map_err(e)?
        .label("training postures")
        .legend(|(x, y)| Circle::new((x + 8, y), 3, RGBColor(20, 20, 20).filled()));
    legend(&mut c, SeriesLabelPosition::LowerRight).map_err(e)?;
    Ok(())
}
