//! Area of interest: a sphere the user draws around the part to be grasped; only the
//! triangles it touches take part in the optimization.

use std::str::FromStr;

use glam::{Vec3, Vec3A};

use super::Mesh;
use super::triangle::closest_on_triangle;

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AreaOfInterest {
    pub center: Vec3,
    /// Metres.
    pub radius: f32,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AoiError {
    #[error("an area of interest is 'x,y,z,r' (four numbers, metres), not '{0}'")]
    Syntax(String),
    #[error("the area of interest needs a positive, finite radius and a finite centre")]
    Invalid,
    #[error("the area of interest (centre {center:?}, radius {radius} m) touches no triangle of the object")]
    Misses { center: Vec3, radius: f32 },
}

impl FromStr for AreaOfInterest {
    type Err = AoiError;
    fn from_str(s: &str) -> Result<Self, AoiError> {
        let v: Vec<f32> = s
            .split(',')
            .map(|w| w.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|_| AoiError::Syntax(s.to_string()))?;
        let [x, y, z, r] = v[..] else {
            return Err(AoiError::Syntax(s.to_string()));
        };
        let aoi = AreaOfInterest {
            center: Vec3::new(x, y, z),
            radius: r,
        };
        if !(aoi.center.is_finite() && r.is_finite() && r > 0.0) {
            return Err(AoiError::Invalid);
        }
        Ok(aoi)
    }
}

impl AreaOfInterest {
    /// Whether triangle `(a, b, c)` has a point inside the sphere.
    pub fn touches(&self, corners: [Vec3; 3]) -> bool {
        let [a, b, c] = corners.map(Vec3A::from);
        let (x, _) = closest_on_triangle(Vec3A::from(self.center), a, b, c);
        x.distance_squared(self.center.into()) <= self.radius * self.radius
    }

    /// The triangles of `mesh` the sphere touches, with their vertices, and for each
    /// kept triangle its index in `mesh`.
    pub fn crop(&self, mesh: &Mesh) -> Result<(Mesh, Vec<u32>), AoiError> {
        let kept: Vec<u32> = (0..mesh.triangles.len())
            .filter(|&t| self.touches(mesh.corners(t)))
            .map(|t| t as u32)
            .collect();
        if kept.is_empty() {
            return Err(AoiError::Misses {
                center: self.center,
                radius: self.radius,
            });
        }
        let out = Mesh::compact(&mesh.positions, kept.iter().map(|&t| mesh.triangles[t as usize]));
        Ok((out, kept))
    }
}
