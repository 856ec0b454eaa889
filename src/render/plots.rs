//! Grasp-space pictures (paper Fig. 1 middle and Fig. 2), drawn on the CPU: the GMM
//! density over the PCA plane as a heatmap with the training points and the tau
//! contour, and a grid of hand postures re-projected from the plane, drawn as
//! skeletons (the GPU thumbnail renderer will draw them as hands once it exists).

use glam::{Mat3, Vec3};
use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_circle_mut, draw_hollow_rect_mut};
use imageproc::rect::Rect;

use crate::hand::Hand;
use crate::space::GraspSpace;

/// The plane's extent shown: the preview points' range, or +-2.5 standard deviations.
pub fn plane_extent(space: &GraspSpace) -> [[f64; 2]; 2] {
    let sd: Vec<f64> = space.pca.variances.iter().take(2).map(|v| v.sqrt().max(1e-6)).collect();
    let sd = |k: usize| sd.get(k).copied().unwrap_or(1.0);
    let mut lo = [-2.5 * sd(0), -2.5 * sd(1)];
    let mut hi = [2.5 * sd(0), 2.5 * sd(1)];
    for p in &space.preview {
        for k in 0..2.min(p.len()) {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    for k in 0..2 {
        let pad = 0.08 * (hi[k] - lo[k]);
        lo[k] -= pad;
        hi[k] += pad;
    }
    [lo, hi]
}

/// Viridis, by a few of its control points.
fn viridis(t: f64) -> Rgb<u8> {
    const STOPS: [[f64; 3]; 6] = [
        [68.0, 1.0, 84.0],
        [65.0, 68.0, 135.0],
        [42.0, 120.0, 142.0],
        [34.0, 168.0, 132.0],
        [122.0, 209.0, 81.0],
        [253.0, 231.0, 37.0],
    ];
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f64;
    let c = |k: usize| (STOPS[i][k] + f * (STOPS[i + 1][k] - STOPS[i][k])) as u8;
    Rgb([c(0), c(1), c(2)])
}

/// The density heatmap: log-density over the first two grasp-space axes (the exact
/// marginal when there are more), training points as dots, the tau contour in white.
pub fn density_map(space: &GraspSpace, size: u32) -> RgbImage {
    let [lo, hi] = plane_extent(space);
    let marginal = space.gmm.marginal(space.dims().min(2));
    let two = space.dims() >= 2;
    let at = |px: u32, py: u32| {
        let x = lo[0] + (px as f64 + 0.5) / size as f64 * (hi[0] - lo[0]);
        let y = hi[1] - (py as f64 + 0.5) / size as f64 * (hi[1] - lo[1]);
        if two {
            marginal.log_density(&[x, y])
        } else {
            marginal.log_density(&[x])
        }
    };
    let logs: Vec<f64> = (0..size * size).map(|i| at(i % size, i / size)).collect();
    let top = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let bottom = space.log_tau - 4.0;
    let mut img = RgbImage::from_fn(size, size, |x, y| {
        viridis((logs[(y * size + x) as usize] - bottom) / (top - bottom))
    });
    // The tau contour: feasible pixels with an infeasible neighbour.
    let feasible = |x: u32, y: u32| logs[(y * size + x) as usize] >= space.log_tau;
    for y in 1..size - 1 {
        for x in 1..size - 1 {
            if feasible(x, y)
                && (!feasible(x - 1, y) || !feasible(x + 1, y) || !feasible(x, y - 1) || !feasible(x, y + 1))
            {
                img.put_pixel(x, y, Rgb([255, 255, 255]));
            }
        }
    }
    for p in &space.preview {
        let px = ((p[0] - lo[0]) / (hi[0] - lo[0]) * size as f64) as i32;
        let py = if two {
            ((hi[1] - p[1]) / (hi[1] - lo[1]) * size as f64) as i32
        } else {
            size as i32 / 2
        };
        draw_filled_circle_mut(&mut img, (px, py), 1, Rgb([20, 20, 20]));
    }
    img
}

/// A thick line, by stamping discs.
fn thick_line(img: &mut RgbImage, a: (f32, f32), b: (f32, f32), r: i32, c: Rgb<u8>) {
    let steps = ((b.0 - a.0).hypot(b.1 - a.1).ceil() as i32).max(1);
    for s in 0..=steps {
        let t = s as f32 / steps as f32;
        draw_filled_circle_mut(
            img,
            ((a.0 + t * (b.0 - a.0)) as i32, (a.1 + t * (b.1 - a.1)) as i32),
            r,
            c,
        );
    }
}

const DIGIT_COLOURS: [Rgb<u8>; 5] = [
    Rgb([214, 39, 40]),
    Rgb([31, 119, 180]),
    Rgb([148, 103, 189]),
    Rgb([44, 160, 44]),
    Rgb([255, 127, 14]),
];

/// Draws a hand posture as a skeleton in a `cell`-pixel square at `(ox, oy)`, seen
/// from the thumb side, a little from the back and below, so that flexion shows.
pub fn draw_skeleton(img: &mut RgbImage, hand: &Hand, posture: &crate::hand::Posture, ox: u32, oy: u32, cell: u32) {
    let pose = hand.forward(posture);
    let view = Mat3::from_rotation_x(-1.2) * Mat3::from_rotation_z(0.35);
    let scale = cell as f32 * 0.8 / hand.length;
    let centre = Vec3::new(0.5 * hand.length, 0.0, 0.0);
    let project = |p: Vec3| {
        let q = view * (p - centre);
        (
            ox as f32 + cell as f32 * 0.5 + q.x * scale,
            oy as f32 + cell as f32 * 0.5 - q.y * scale,
        )
    };
    let wrist = project(Vec3::ZERO);
    let r = (cell / 80).max(1) as i32;
    for d in 0..5 {
        let mut prev = wrist;
        for k in 0..3 {
            let p = project(pose.positions[3 * d + k]);
            thick_line(
                img,
                prev,
                p,
                r,
                if k == 0 { Rgb([90, 90, 90]) } else { DIGIT_COLOURS[d] },
            );
            prev = p;
        }
        let tip = project(pose.tips[d]);
        thick_line(img, prev, tip, r, DIGIT_COLOURS[d]);
        draw_filled_circle_mut(img, (tip.0 as i32, tip.1 as i32), r + 1, DIGIT_COLOURS[d]);
    }
    draw_filled_circle_mut(img, (wrist.0 as i32, wrist.1 as i32), r + 2, Rgb([60, 60, 60]));
}

/// A `n x n` grid of postures re-projected from the first two grasp-space axes over
/// the plane's extent (other coordinates 0), the feasible ones on white, those below
/// tau on pink: rendered hands when a thumbnail renderer is given (paper Fig. 2),
/// skeleton drawings otherwise.
pub fn posture_grid(
    space: &GraspSpace,
    hand: &Hand,
    n: u32,
    cell: u32,
    mut renderer: Option<&mut crate::render::thumbnail::Thumbnailer>,
) -> RgbImage {
    let [lo, hi] = plane_extent(space);
    let mut img = RgbImage::from_pixel(n * cell, n * cell, Rgb([255, 255, 255]));
    for row in 0..n {
        for col in 0..n {
            let mut x = vec![0f64; space.dims()];
            x[0] = lo[0] + (col as f64 + 0.5) / n as f64 * (hi[0] - lo[0]);
            if x.len() > 1 {
                x[1] = hi[1] - (row as f64 + 0.5) / n as f64 * (hi[1] - lo[1]);
            }
            let feasible = space.is_feasible(&x);
            let (ox, oy) = (col * cell, row * cell);
            if !feasible {
                for y in oy..oy + cell {
                    for xx in ox..ox + cell {
                        img.put_pixel(xx, y, Rgb([250, 225, 228]));
                    }
                }
            }
            let posture = space.pca.reproject(&x);
            let rendered = renderer.as_deref_mut().and_then(|r| {
                let wrist = crate::hand::WristPose::default();
                r.render(
                    &crate::hand::shape::posed_hand(hand, &posture, &wrist),
                    &wrist,
                    hand.side,
                )
                .ok()
            });
            match rendered {
                Some(t) => {
                    // Background pixels keep the cell's tint.
                    for (x, y, p) in t.enumerate_pixels() {
                        if p.0 != [255, 255, 255] && x < cell && y < cell {
                            img.put_pixel(ox + x, oy + y, *p);
                        }
                    }
                }
                None => draw_skeleton(&mut img, hand, &posture, ox, oy, cell),
            }
            draw_hollow_rect_mut(
                &mut img,
                Rect::at(ox as i32, oy as i32).of_size(cell, cell),
                Rgb([200, 200, 200]),
            );
        }
    }
    img
}

/// Colours of chart series, in order.
pub const SERIES_COLOURS: [Rgb<u8>; 4] = [
    Rgb([31, 119, 180]),
    Rgb([255, 127, 14]),
    Rgb([44, 160, 44]),
    Rgb([214, 39, 40]),
];

fn axes(img: &mut RgbImage, margin: i32) {
    let (w, h) = (img.width() as i32, img.height() as i32);
    let grey = Rgb([60, 60, 60]);
    imageproc::drawing::draw_line_segment_mut(
        img,
        (margin as f32, (h - margin) as f32),
        ((w - margin / 2) as f32, (h - margin) as f32),
        grey,
    );
    imageproc::drawing::draw_line_segment_mut(
        img,
        (margin as f32, (h - margin) as f32),
        (margin as f32, (margin / 2) as f32),
        grey,
    );
}

/// Bars of `(mean, standard deviation)` from zero, left to right in
/// [`SERIES_COLOURS`] order, with error bars (paper Fig. 5). Ticks every `tick`.
pub fn bar_chart(bars: &[(f64, f64)], tick: f64) -> RgbImage {
    let (w, h, margin) = (480u32, 360u32, 40i32);
    let mut img = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    let top = bars.iter().map(|(m, s)| m + s).fold(1e-9, f64::max) * 1.1;
    let y = |v: f64| (h as i32 - margin) as f32 - (v / top) as f32 * (h as i32 - margin * 3 / 2) as f32;
    let mut t = 0.0;
    while t <= top && tick > 0.0 {
        imageproc::drawing::draw_line_segment_mut(
            &mut img,
            (margin as f32 - 5.0, y(t)),
            ((w - 20) as f32, y(t)),
            Rgb([225, 225, 225]),
        );
        t += tick;
    }
    axes(&mut img, margin);
    let slot = (w as i32 - margin * 2) / bars.len().max(1) as i32;
    for (i, &(mean, sd)) in bars.iter().enumerate() {
        let x0 = margin + i as i32 * slot + slot / 5;
        let x1 = x0 + slot * 3 / 5;
        let (ytop, ybase) = (y(mean), y(0.0));
        imageproc::drawing::draw_filled_rect_mut(
            &mut img,
            Rect::at(x0, ytop as i32).of_size((x1 - x0) as u32, (ybase - ytop).max(1.0) as u32),
            SERIES_COLOURS[i % SERIES_COLOURS.len()],
        );
        let xm = ((x0 + x1) / 2) as f32;
        let black = Rgb([0, 0, 0]);
        imageproc::drawing::draw_line_segment_mut(&mut img, (xm, y(mean - sd)), (xm, y(mean + sd)), black);
        for v in [mean - sd, mean + sd] {
            imageproc::drawing::draw_line_segment_mut(&mut img, (xm - 8.0, y(v)), (xm + 8.0, y(v)), black);
        }
    }
    img
}

/// Series of `(x, y)` points on log-log axes, in [`SERIES_COLOURS`] order, with a grid
/// line at every power of ten (paper Table 1 as a chart).
pub fn loglog_chart(series: &[Vec<(f64, f64)>]) -> RgbImage {
    let (w, h, margin) = (480u32, 360u32, 40i32);
    let mut img = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    let pts: Vec<(f64, f64)> = series
        .iter()
        .flatten()
        .copied()
        .filter(|p| p.0 > 0.0 && p.1 > 0.0)
        .collect();
    let lx = |v: f64| v.log10();
    let (x0, x1) = (
        pts.iter().map(|p| lx(p.0)).fold(f64::INFINITY, f64::min).floor(),
        pts.iter().map(|p| lx(p.0)).fold(f64::NEG_INFINITY, f64::max).ceil(),
    );
    let (y0, y1) = (
        pts.iter().map(|p| lx(p.1)).fold(f64::INFINITY, f64::min).floor(),
        pts.iter().map(|p| lx(p.1)).fold(f64::NEG_INFINITY, f64::max).ceil(),
    );
    let px = |v: f64| margin as f32 + ((lx(v) - x0) / (x1 - x0).max(1e-9)) as f32 * (w as i32 - margin * 3 / 2) as f32;
    let py = |v: f64| {
        (h as i32 - margin) as f32 - ((lx(v) - y0) / (y1 - y0).max(1e-9)) as f32 * (h as i32 - margin * 3 / 2) as f32
    };
    let grid = Rgb([225, 225, 225]);
    for e in x0 as i32..=x1 as i32 {
        let x = px(10f64.powi(e));
        imageproc::drawing::draw_line_segment_mut(
            &mut img,
            (x, (margin / 2) as f32),
            (x, (h as i32 - margin) as f32),
            grid,
        );
    }
    for e in y0 as i32..=y1 as i32 {
        let y = py(10f64.powi(e));
        imageproc::drawing::draw_line_segment_mut(&mut img, (margin as f32, y), ((w - 20) as f32, y), grid);
    }
    axes(&mut img, margin);
    for (i, s) in series.iter().enumerate() {
        let c = SERIES_COLOURS[i % SERIES_COLOURS.len()];
        let s: Vec<&(f64, f64)> = s.iter().filter(|p| p.0 > 0.0 && p.1 > 0.0).collect();
        for w2 in s.windows(2) {
            thick_line(&mut img, (px(w2[0].0), py(w2[0].1)), (px(w2[1].0), py(w2[1].1)), 1, c);
        }
        for p in s {
            draw_filled_circle_mut(&mut img, (px(p.0) as i32, py(p.1) as i32), 4, c);
        }
    }
    img
}
