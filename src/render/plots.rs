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
/// tau on pink.
pub fn posture_grid(space: &GraspSpace, hand: &Hand, n: u32, cell: u32) -> RgbImage {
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
            draw_hollow_rect_mut(
                &mut img,
                Rect::at(ox as i32, oy as i32).of_size(cell, cell),
                Rgb([200, 200, 200]),
            );
            draw_skeleton(&mut img, hand, &space.pca.reproject(&x), ox, oy, cell);
        }
    }
    img
}
