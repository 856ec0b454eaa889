//! Bounded proximity queries: the closest point of the mesh to a segment or to a
//! planar convex quadrilateral, if the mesh comes within a given distance of it.
//!
//! These are the hand's collision queries: a finger segment is a capsule (a segment
//! swept by a sphere of radius r) and the palm a rounded slab (a quadrilateral swept
//! by a sphere), so the hand's surface enters the object exactly where the mesh comes
//! closer than r to the core. A query bounded by r prunes every BVH node farther than
//! r at once, which is most of them, and is exact for that purpose: when it finds
//! nothing, nothing is that close.

use glam::{Vec3, Vec3A, Vec4};

use super::Surface;
use super::bvh4::{EMPTY, Node4};
use super::segment::{quad_triangle, segment_triangle};

/// Where the mesh comes closest to a query's core.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proximity {
    /// Metres; 0 where the core crosses the mesh.
    pub distance: f32,
    /// The closest point on the core.
    pub on_core: Vec3,
    /// The closest point on the mesh.
    pub on_mesh: Vec3,
    /// Index of the triangle in [`Mesh::triangles`](crate::mesh::Mesh::triangles).
    pub triangle: u32,
}

/// A query's core: a segment or a planar convex quadrilateral.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Core {
    Segment([Vec3; 2]),
    Quad([Vec3; 4]),
}

/// What a traversal may prune with: the core's box, and a cheaper-to-beat bound.
struct Prepared {
    core: Core,
    seg: [Vec3A; 2],
    quad: [Vec3A; 4],
    lo: Vec3A,
    hi: Vec3A,
    /// The quadrilateral's unit normal and offset (`n . x = d` on its plane).
    plane: (Vec3A, f32),
    /// Its edges' outward unit normals in the plane and offsets (`m . x <= e` inside).
    edges: [(Vec3A, f32); 4],
}

impl Prepared {
    fn new(core: Core) -> Prepared {
        let pts: Vec<Vec3A> = match core {
            Core::Segment(s) => s.iter().map(|&p| p.into()).collect(),
            Core::Quad(q) => q.iter().map(|&p| p.into()).collect(),
        };
        let lo = pts.iter().fold(Vec3A::splat(f32::INFINITY), |m, &p| m.min(p));
        let hi = pts.iter().fold(Vec3A::splat(f32::NEG_INFINITY), |m, &p| m.max(p));
        let seg = [pts[0], pts[1]];
        let quad = match core {
            Core::Quad(q) => q.map(Vec3A::from),
            Core::Segment(_) => [pts[0], pts[1], pts[1], pts[0]],
        };
        let n = (quad[2] - quad[0]).cross(quad[3] - quad[1]).normalize_or_zero();
        let edges = std::array::from_fn(|k| {
            let m = (quad[(k + 1) % 4] - quad[k]).cross(n).normalize_or_zero();
            (m, m.dot(quad[k]))
        });
        Prepared {
            core,
            seg,
            quad,
            lo,
            hi,
            plane: (n, n.dot(quad[0])),
            edges,
        }
    }

    /// Lower bounds of the squared distance from the core to anything in each of a
    /// four-wide node's boxes (infinite for empty slots): the larger of the gap between
    /// the box and the core's box and, for a segment, the segment's distance to the
    /// box's centre less its half diagonal, or, for a quadrilateral, how far the box is
    /// beyond its plane or beyond any of its edges.
    #[inline]
    fn node_bounds(&self, node: &Node4) -> [f32; 4] {
        let splat = |v: Vec3A| [Vec4::splat(v.x), Vec4::splat(v.y), Vec4::splat(v.z)];
        let (clo, chi) = (splat(self.lo), splat(self.hi));
        let mut gap2 = Vec4::ZERO;
        let mut centre = [Vec4::ZERO; 3];
        let mut half = [Vec4::ZERO; 3];
        for a in 0..3 {
            let g = (node.lo[a] - chi[a]).max(clo[a] - node.hi[a]).max(Vec4::ZERO);
            gap2 += g * g;
            centre[a] = 0.5 * (node.lo[a] + node.hi[a]);
            half[a] = 0.5 * (node.hi[a] - node.lo[a]);
        }
        let mut d = gap2.sqrt();
        let dot = |v: [Vec4; 3], w: Vec3A| v[0] * w.x + v[1] * w.y + v[2] * w.z;
        match self.core {
            Core::Segment(_) => {
                let (p, q) = (self.seg[0], self.seg[1]);
                let ab = q - p;
                let l2 = ab.dot(ab);
                let rel = [
                    centre[0] - Vec4::splat(p.x),
                    centre[1] - Vec4::splat(p.y),
                    centre[2] - Vec4::splat(p.z),
                ];
                let t = if l2 > 0.0 {
                    (dot(rel, ab) / l2).clamp(Vec4::ZERO, Vec4::ONE)
                } else {
                    Vec4::ZERO
                };
                let mut e2 = Vec4::ZERO;
                for a in 0..3 {
                    let e = rel[a] - t * ab[a];
                    e2 += e * e;
                }
                let hl = (half[0] * half[0] + half[1] * half[1] + half[2] * half[2]).sqrt();
                d = d.max(e2.sqrt() - hl);
            }
            Core::Quad(_) => {
                let (n, off) = self.plane;
                let na = n.abs();
                let reach = half[0] * na.x + half[1] * na.y + half[2] * na.z;
                d = d.max((dot(centre, n) - Vec4::splat(off)).abs() - reach);
                for (m, e) in self.edges {
                    let ma = m.abs();
                    let r = half[0] * ma.x + half[1] * ma.y + half[2] * ma.z;
                    d = d.max(dot(centre, m) - r - Vec4::splat(e));
                }
            }
        }
        let d = d.max(Vec4::ZERO);
        let mut out = (d * d).to_array();
        for lane in 0..4 {
            if node.count[lane] == EMPTY {
                out[lane] = f32::INFINITY;
            }
        }
        out
    }

    /// The triangle's closest points, or `None` when it cannot beat `best` (squared):
    /// a triangle whose box is that far from the core's box, a core wholly on one side
    /// of the triangle's plane (unit normal `n`), farther than that, or (a
    /// quadrilateral) a triangle wholly on one side of the core's plane, farther, is
    /// passed over.
    #[inline]
    fn triangle(&self, a: Vec3A, b: Vec3A, c: Vec3A, n: Vec3A, best: f32) -> Option<(f32, Vec3A, Vec3A)> {
        // The triangle's box against the core's box.
        let gap = (a.min(b).min(c) - self.hi)
            .max(self.lo - a.max(b).max(c))
            .max(Vec3A::ZERO);
        if gap.length_squared() > best * 1.0001 {
            return None;
        }
        // With a margin for rounding, so that near ties are decided by the exact test.
        let r = best.sqrt() * 1.0001;
        let beyond = |d: &[f32]| d.iter().all(|&x| x > r) || d.iter().all(|&x| x < -r);
        match self.core {
            Core::Segment(_) => {
                if beyond(&[n.dot(self.seg[0] - a), n.dot(self.seg[1] - a)]) {
                    return None;
                }
                Some(segment_triangle(self.seg[0], self.seg[1], a, b, c))
            }
            Core::Quad(_) => {
                if beyond(&self.quad.map(|q| n.dot(q - a))) {
                    return None;
                }
                let (m, off) = self.plane;
                if beyond(&[m.dot(a) - off, m.dot(b) - off, m.dot(c) - off]) {
                    return None;
                }
                Some(quad_triangle(&self.quad, a, b, c))
            }
        }
    }
}

impl Surface {
    /// The closest point of the mesh to `core`, if the mesh comes closer than `bound`
    /// (metres); `None` when it does not.
    ///
    /// ```
    /// use glam::Vec3;
    /// use graspforge::mesh::{Mesh, Surface, proximity::Core};
    /// // A unit tetrahedron.
    /// let mesh = Mesh {
    ///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
    ///     triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    /// };
    /// let s = Surface::new(mesh);
    /// let below = Core::Segment([Vec3::new(0.1, 0.1, -0.5), Vec3::new(0.2, 0.1, -0.5)]);
    /// assert!(s.proximity(below, 0.4).is_none());
    /// let p = s.proximity(below, 0.6).unwrap();
    /// assert!((p.distance - 0.5).abs() < 1e-6);
    /// ```
    pub fn proximity(&self, core: Core, bound: f32) -> Option<Proximity> {
        let q = Prepared::new(core);
        let mut found = (usize::MAX, Vec3A::ZERO, Vec3A::ZERO);
        let best = self.bvh4.nearest(
            bound * bound,
            |node| q.node_bounds(node),
            |first, count, mut best| {
                for slot in first as usize..(first + count) as usize {
                    let [a, b, c] = self.slot_corners[slot].map(Vec3A::from);
                    if let Some((d2, on_core, on_mesh)) = q.triangle(a, b, c, self.slot_normals[slot], best)
                        && d2 < best
                    {
                        best = d2;
                        found = (slot, on_core, on_mesh);
                    }
                }
                best
            },
        );
        self.found(best, found)
    }

    fn found(&self, d2: f32, (slot, on_core, on_mesh): (usize, Vec3A, Vec3A)) -> Option<Proximity> {
        (slot != usize::MAX).then(|| Proximity {
            distance: d2.sqrt(),
            on_core: on_core.into(),
            on_mesh: on_mesh.into(),
            triangle: self.bvh.triangles[slot],
        })
    }

    /// The same answer by testing every triangle: the reference for tests.
    pub fn proximity_brute_force(&self, core: Core, bound: f32) -> Option<Proximity> {
        let q = Prepared::new(core);
        let mut best = bound * bound;
        let mut found = (usize::MAX, Vec3A::ZERO, Vec3A::ZERO);
        for (slot, corners) in self.slot_corners.iter().enumerate() {
            let [a, b, c] = corners.map(Vec3A::from);
            if let Some((d2, on_core, on_mesh)) = q.triangle(a, b, c, self.slot_normals[slot], best)
                && d2 < best
            {
                best = d2;
                found = (slot, on_core, on_mesh);
            }
        }
        self.found(best, found)
    }
}
