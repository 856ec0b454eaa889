//! Grasp-space pictures (paper Fig. 1 middle and Fig. 2), drawn on the CPU: the GMM
//! density over the PCA plane as a heatmap with the training points and the tau
//! contour (a chart with axes and a legend, [`density_chart`]), and a grid of hand postures re-projected from the plane, drawn as
//! skeletons (the GPU thumbnail renderer will draw them as hands once it exists).

use glam::{Mat3, Vec3};
use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_circle_mut, draw_hollow_rect_mut};
use imageproc::rect::Rect;

use super::charts;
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

/// The density chart ([`charts::Spec::Density`]): log-density over the first two
/// grasp-space axes (the exact marginal when there are more) on a `cells` x `cells`
/// grid, the training points as dots, the tau contour in white; axes, ticks and a
/// legend. `width` x `height` pixels.
pub fn density_chart(space: &GraspSpace, label: &str, cells: usize, width: u32, height: u32) -> charts::Chart {
    let [lo, hi] = plane_extent(space);
    let marginal = space.gmm.marginal(space.dims().min(2));
    let two = space.dims() >= 2;
    let values: Vec<f64> = (0..cells * cells)
        .map(|i| {
            let x = lo[0] + ((i % cells) as f64 + 0.5) / cells as f64 * (hi[0] - lo[0]);
            let y = lo[1] + ((i / cells) as f64 + 0.5) / cells as f64 * (hi[1] - lo[1]);
            if two {
                marginal.log_density(&[x, y])
            } else {
                marginal.log_density(&[x])
            }
        })
        .collect();
    let mid = 0.5 * (lo[1] + hi[1]);
    let points: Vec<(f64, f64)> = space
        .preview
        .iter()
        .map(|p| (p[0], if two { p[1] } else { mid }))
        .collect();
    let title = format!("Grasp space \"{label}\": log-density (viridis, low to high)");
    charts::chart_sized(
        &charts::Spec::Density {
            title: &title,
            x_title: "grasp-space coordinate 1 (PCA, radians)",
            y_title: if two {
                "grasp-space coordinate 2 (PCA, radians)"
            } else {
                "(a one-dimensional space)"
            },
            lo: (lo[0], lo[1]),
            hi: (hi[0], hi[1]),
            cells,
            values: &values,
            log_tau: space.log_tau,
            points: &points,
        },
        width,
        height,
    )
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
                    crate::render::thumbnail::Thumbnailer::back_view(&wrist, hand.side),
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
