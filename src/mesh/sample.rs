//! Seeded random points on and near a surface, area-weighted.

use glam::Vec3;
use rand::Rng;

use super::Mesh;
use super::triangle::face_normal;

/// A point on the surface with the normal of its triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceSample {
    pub point: Vec3,
    pub normal: Vec3,
    pub triangle: u32,
}

/// `n` points drawn uniformly by area over the mesh.
pub fn surface_points(mesh: &Mesh, n: usize, rng: &mut impl Rng) -> Vec<SurfaceSample> {
    let mut cumulative = Vec::with_capacity(mesh.triangles.len());
    let mut total = 0f64;
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(t).map(|p| p.as_dvec3());
        total += 0.5 * (b - a).cross(c - a).length();
        cumulative.push(total);
    }
    (0..n)
        .map(|_| {
            let x = rng.random::<f64>() * total;
            let t = cumulative.partition_point(|&c| c < x).min(mesh.triangles.len() - 1);
            let [a, b, c] = mesh.corners(t);
            let (mut u, mut v) = (rng.random::<f32>(), rng.random::<f32>());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            SurfaceSample {
                point: a + u * (b - a) + v * (c - a),
                normal: face_normal(a, b, c),
                triangle: t as u32,
            }
        })
        .collect()
}

/// `n` points within `band` metres of the surface: surface points moved along their
/// normal by a uniform offset in `[-band, band]`.
pub fn near_surface_points(mesh: &Mesh, n: usize, band: f32, rng: &mut impl Rng) -> Vec<Vec3> {
    surface_points(mesh, n, rng)
        .into_iter()
        .map(|s| s.point + s.normal * rng.random_range(-band..=band))
        .collect()
}

/// `n` points uniform in the mesh's bounding box grown by `margin` x its size on each side.
pub fn box_points(mesh: &Mesh, n: usize, margin: f32, rng: &mut impl Rng) -> Vec<Vec3> {
    let (lo, hi) = mesh.bounds().unwrap_or((Vec3::ZERO, Vec3::ZERO));
    let pad = (hi - lo) * margin;
    let (lo, hi) = (lo - pad, hi + pad);
    (0..n)
        .map(|_| lo + (hi - lo) * Vec3::new(rng.random(), rng.random(), rng.random()))
        .collect()
}
