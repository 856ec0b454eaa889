//! The object's centre and radius, the frame torques are measured in: the centre of
//! mass of the solid when the mesh is watertight and encloses a volume, else the
//! area-weighted centroid of its surface; the radius is the largest distance from that
//! centre to a vertex.

use glam::{DVec3, Vec3};

use super::Surface;

/// Centre and radius (metres), see the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extent {
    pub centre: Vec3,
    pub radius: f32,
}

/// The object's centre and radius; `None` for a mesh without triangles or area.
pub fn extent(surface: &Surface) -> Option<Extent> {
    let mesh = &surface.mesh;
    let (mut volume, mut moment) = (0.0f64, DVec3::ZERO);
    let (mut area, mut weighted) = (0.0f64, DVec3::ZERO);
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(t).map(|p| p.as_dvec3());
        // Signed tetrahedron with the origin, and the triangle's own area.
        let v = a.dot(b.cross(c)) / 6.0;
        volume += v;
        moment += v * (a + b + c) / 4.0;
        let s = 0.5 * (b - a).cross(c - a).length();
        area += s;
        weighted += s * (a + b + c) / 3.0;
    }
    if area <= 0.0 {
        return None;
    }
    let surface_centroid = weighted / area;
    let solid = surface.topology.watertight() && volume.abs() > 1e-12 * area.powf(1.5);
    let centre = if solid { moment / volume } else { surface_centroid };
    let radius = mesh
        .positions
        .iter()
        .map(|p| p.as_dvec3().distance(centre))
        .fold(0.0, f64::max);
    Some(Extent {
        centre: centre.as_vec3(),
        radius: radius as f32,
    })
}
