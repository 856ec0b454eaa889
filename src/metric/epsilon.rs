//! Force closure: the Ferrari–Canny epsilon (Q1) of a set of point contacts with
//! friction.
//!
//! # Conventions
//! - Each contact pushes along its inward unit normal; its friction cone (coefficient
//!   `mu`) is linearised by `edges` forces `n + mu (cos t t1 + sin t t2)`, t = 2 pi k /
//!   edges, each of normal component 1 (the L1 convention: the contacts' normal forces
//!   sum to at most 1); `t1` is `n x X` normalised (`n x Y` when `n` is within 26
//!   degrees of X), `t2 = n x t1`.
//! - A force `f` at `p` gives the wrench `(f, (p - c) x f / r)`: torques about the
//!   object's centre `c`, divided by its radius `r` (the largest distance from `c` to
//!   a vertex), so that forces and torques have the same unit.
//! - Q1 is the radius of the largest ball about the origin inside the convex hull of
//!   those wrenches: the smallest disturbance wrench, in any direction, that the grasp
//!   cannot resist with unit normal force. A grasp is in **force closure** when Q1 > 0;
//!   a hull that does not span all six dimensions (two opposite contacts cannot resist
//!   torsion about the line between them) has Q1 = 0.
//!
//! The hull is computed by quickhull in six dimensions ([`convex_hull`]), in f64, on
//! the wrenches moved by at most 1e-5 of their scale (a fixed, seeded "joggle", as
//! qhull's `QJ`) so that no seven of them lie on one hyperplane (the edges of one
//! cone lie on a circle). Q1 is then good to about the joggle: each point moves by at
//! most sqrt(6) x 1e-5 of the wrenches' scale (the largest wrench, about 1.1 to 2.3),
//! and a Q1 within 3e-5 of it counts as 0.
//!
//! ```
//! use glam::Vec3;
//! use graspforge::metric::epsilon::{Contact, epsilon};
//!
//! // Two opposite fingertips on a unit ball: no resistance to torsion about their line.
//! let pinch = [Contact::new(Vec3::X, -Vec3::X), Contact::new(-Vec3::X, Vec3::X)];
//! assert_eq!(epsilon(&pinch, Vec3::ZERO, 1.0, 0.5, 8), 0.0);
//! // Four contacts at the corners of a tetrahedron hold it.
//! let s = 1.0 / 3f32.sqrt();
//! let tetra = [[1., 1., 1.], [1., -1., -1.], [-1., 1., -1.], [-1., -1., 1.]]
//!     .map(|p| Vec3::from(p) * s)
//!     .map(|p| Contact::new(p, -p));
//! assert!(epsilon(&tetra, Vec3::ZERO, 1.0, 0.5, 8) > 0.05);
//! ```

use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::Surface;

use glam::{DVec3, Vec3};

/// A point contact: where, and the inward unit normal (the direction it pushes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    pub point: Vec3,
    pub normal: Vec3,
}

impl Contact {
    pub fn new(point: Vec3, normal: Vec3) -> Contact {
        Contact { point, normal }
    }
}

/// The friction cone's edges: 8, as in the field's usual linearisation.
pub const CONE_EDGES: usize = 8;

/// A wrench: force, then torque over the object's radius.
pub type Wrench = [f64; 6];

/// The primitive wrenches of the contacts' linearised friction cones (see the module's
/// conventions), `edges` per contact.
pub fn primitive_wrenches(contacts: &[Contact], centre: Vec3, radius: f32, mu: f32, edges: usize) -> Vec<Wrench> {
    let (c, r, mu) = (
        centre.as_dvec3(),
        f64::from(radius.max(f32::MIN_POSITIVE)),
        f64::from(mu),
    );
    let mut out = Vec::with_capacity(contacts.len() * edges);
    for contact in contacts {
        let n = contact.normal.as_dvec3().normalize_or_zero();
        if n == DVec3::ZERO {
            continue;
        }
        // The cone's first edge leans along n x X (n x Y when n is near X).
        let t1 = n.cross(if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y }).normalize();
        let t2 = n.cross(t1);
        let arm = contact.point.as_dvec3() - c;
        for k in 0..edges {
            let t = std::f64::consts::TAU * k as f64 / edges as f64;
            let f = n + mu * (t.cos() * t1 + t.sin() * t2);
            let tau = arm.cross(f) / r;
            out.push([f.x, f.y, f.z, tau.x, tau.y, tau.z]);
        }
    }
    out
}

/// The contacts of a grasp's sensors: each sensor whose gap is at most `tolerance`
/// (metres) touches at its closest point, pushing along the line from its centre to
/// that point (or the surface's inward normal, where the centre is on the surface).
pub fn sensor_contacts(sensors: &[super::SensorReading], tolerance: f32) -> Vec<Contact> {
    sensors
        .iter()
        .filter(|r| (r.signed_distance - r.radius).abs() <= tolerance)
        .map(|r| {
            let v = r.closest_point - r.center;
            let inward = match v.length() {
                l if l > 1e-9 && r.signed_distance >= 0.0 => v / l,
                l if l > 1e-9 => -v / l,
                _ => -r.normal,
            };
            Contact::new(r.closest_point, inward)
        })
        .collect()
}

/// The contacts of the hand's collision primitives (its capsules and the palm's slab)
/// on `surface`: each whose surface's true gap is at most `tolerance` (metres) and
/// whose core is outside touches at the mesh's closest point, pushing along the line
/// from its core to that point. One contact per primitive: a phalanx lying along the
/// object touches along a line or a patch, which only adds to what one point resists.
pub fn primitive_contacts(
    surface: &Surface,
    hand: &Hand,
    posture: &Posture,
    wrist: &WristPose,
    tolerance: f32,
) -> Vec<Contact> {
    hand.collision
        .place(&hand.forward(posture), &wrist.matrix())
        .iter()
        .filter_map(|p| surface.proximity(p.core, p.radius + tolerance))
        .filter_map(|x| {
            let v = x.on_mesh - x.on_core;
            let l = v.length();
            (x.distance > 0.0 && l > 1e-9).then(|| Contact::new(x.on_mesh, v / l))
        })
        .collect()
}

/// A grasp in force closure is **stable** when its Q1 is at least this: with the
/// L1 convention, its contacts resist any disturbance of this share of their total
/// normal force (at five digits pressing 3 N, 0.75 N in any direction: most of a
/// 100 g object's weight). Below it, force closure is a technicality a squeeze
/// undoes: of 280 default grasps on seven objects (`graspforge experiment quality
/// --grasps 40`'s), the physics hold test kept 83% of those at or above 0.05 and 56%
/// of those below.
pub const STABLE_EPSILON: f64 = 0.05;

/// Two contacts closer than this (metres), pushing the same way, are one.
pub const SAME_CONTACT_M: f32 = 0.002;
/// ... where the same way is within this angle's cosine (about 11 degrees).
pub const SAME_CONTACT_COS: f32 = 0.98;

/// Every contact of a grasp: its sensors' ([`sensor_contacts`]) and its capsule
/// hand's ([`primitive_contacts`]), a primitive's contact left out where a sensor's
/// (or an earlier one's) is the same ([`SAME_CONTACT_M`], [`SAME_CONTACT_COS`]): a
/// pad's sensor and its phalanx's capsule touch at one place. Force closure is the
/// whole hand's: a power grasp holds with its phalanges and palm as well as its pads.
pub fn grasp_contacts(
    sensors: &[super::SensorReading],
    surface: &Surface,
    hand: &Hand,
    posture: &Posture,
    wrist: &WristPose,
    tolerance: f32,
) -> Vec<Contact> {
    let mut out = sensor_contacts(sensors, tolerance);
    for c in primitive_contacts(surface, hand, posture, wrist, tolerance) {
        let same = out
            .iter()
            .any(|o| o.point.distance(c.point) < SAME_CONTACT_M && o.normal.dot(c.normal) > SAME_CONTACT_COS);
        if !same {
            out.push(c);
        }
    }
    out
}

/// The Ferrari–Canny Q1 of `contacts` (see the module's conventions): 0 when they are
/// not in force closure.
pub fn epsilon(contacts: &[Contact], centre: Vec3, radius: f32, mu: f32, edges: usize) -> f64 {
    q1(&primitive_wrenches(contacts, centre, radius, mu, edges))
}

/// The radius of the largest ball about the origin inside the convex hull of `w`; 0
/// when the origin is not inside or the hull is flat. A set that a hyperplane through
/// the origin separates ([`separated`]: most grasps that are not in force closure)
/// gets its 0 without a hull; the rest are [`q1_of_hull`].
pub fn q1(w: &[Wrench]) -> f64 {
    if separated(w) { 0.0 } else { q1_of_hull(w) }
}

/// Whether a hyperplane through the origin has every wrench strictly on one side, so
/// that the origin is outside their hull and Q1 is 0, found by Gilbert's algorithm
/// for the hull's point nearest the origin (each step moves to the nearest point of
/// the segment towards the wrench that reaches furthest against the current point).
/// The current point `x` certifies it when every wrench has `w . x` above rounding.
/// `false` means not shown within the steps allowed: the origin is inside, on or
/// very near the hull, and the hull decides.
pub fn separated(w: &[Wrench]) -> bool {
    const STEPS: usize = 400;
    let scale = w.iter().map(norm).fold(0.0, f64::max);
    if w.is_empty() || scale == 0.0 {
        return false;
    }
    let mut x = w[0];
    for _ in 0..STEPS {
        let (j, m) = w
            .iter()
            .enumerate()
            .map(|(i, p)| (i, dot(p, &x)))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let xx = dot(&x, &x);
        // Every wrench beyond the plane through the origin normal to x, by more than
        // rounding: separated.
        if m > SEPARATED * scale * xx.sqrt() {
            return true;
        }
        // x is already the nearest point (to rounding), or the origin is reached.
        if xx - m <= 1e-15 * scale * scale || xx.sqrt() < FLAT * scale {
            return false;
        }
        let d = sub(&w[j], &x);
        let t = (-dot(&x, &d) / dot(&d, &d)).clamp(0.0, 1.0);
        x = std::array::from_fn(|k| x[k] + t * d[k]);
    }
    false
}

/// [`q1`] by the convex hull alone.
pub fn q1_of_hull(w: &[Wrench]) -> f64 {
    match convex_hull(w) {
        Ok(hull) => {
            let q = hull.facets.iter().map(|f| f.offset).fold(f64::INFINITY, f64::min);
            // Within the joggle's reach of the origin, the origin may be on the true
            // hull's boundary: not force closure.
            // (A point moves by at most sqrt(6) joggles.)
            if q > 3.0 * hull.joggle { q } else { 0.0 }
        }
        Err(_) => 0.0,
    }
}

/// A facet of a hull: `normal . x <= offset` holds for every point, `normal` a unit
/// vector pointing out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HullFacet {
    pub vertices: [u32; 6],
    pub normal: Wrench,
    pub offset: f64,
}

/// How far (relative to the points' scale) each coordinate is moved at first: see the
/// module docs. Any four edges of one contact's cone lie in one plane, so facets
/// through them are tilted by the joggle alone; their normals are good to about 1e-16
/// over the joggle, and that must stay far below the distances the joggle makes.
pub const JOGGLE: f64 = 1e-5;
/// The largest joggle tried (see [`convex_hull`]).
pub const MAX_JOGGLE: f64 = 1e-3;
/// A point nearer a facet's plane than this share of the points' scale is on it, not
/// outside: rounding, not geometry.
const PLANE: f64 = 1e-12;
/// How far beyond the separating plane, as a share of the scale, every wrench must be
/// for [`separated`]: far above rounding (the wrenches are exact to about 1e-16), and
/// the hull would give 0 for any separated set anyway (within its joggle).
const SEPARATED: f64 = 1e-9;
/// How far outside a facet, as a share of the scale, the check lets a point be.
const CHECK: f64 = 1e-9;
/// Below this share of the points' scale, a direction has no extent: the points are
/// flat (rounding apart, they lie on a hyperplane).
const FLAT: f64 = 1e-9;

fn dot(a: &Wrench, b: &Wrench) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn sub(a: &Wrench, b: &Wrench) -> Wrench {
    std::array::from_fn(|k| a[k] - b[k])
}

/// `v` less its components along the orthonormal `basis`.
fn reject(mut v: Wrench, basis: &[Wrench]) -> Wrench {
    for b in basis {
        let d = dot(&v, b);
        for k in 0..6 {
            v[k] -= d * b[k];
        }
    }
    v
}

fn norm(v: &Wrench) -> f64 {
    dot(v, v).sqrt()
}

/// A small, fixed pseudo-random offset in [-1, 1) for coordinate `k` of point `i`.
fn jitter(i: usize, k: usize) -> f64 {
    let mut x = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (k as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

struct Facet {
    vertices: [u32; 6],
    /// The facet across each ridge: `neighbours[k]` shares every vertex but
    /// `vertices[k]` ([`NONE`] until linked).
    neighbours: [u32; 6],
    normal: Wrench,
    offset: f64,
    outside: Vec<u32>,
    alive: bool,
    /// The last step whose eye sees it.
    seen: usize,
}

/// No facet.
const NONE: u32 = u32::MAX;

/// Bits per vertex index in a [`pack`]ed key: hulls of up to 2^25 points.
const RIDGE_BITS: u32 = 25;

/// Sorted vertex indices packed into one integer ([`RIDGE_BITS`] each), so that keys
/// hash and compare as one word.
fn pack(v: impl Iterator<Item = u32>) -> u128 {
    v.fold(0, |r, x| (r << RIDGE_BITS) | u128::from(x))
}

/// A convex hull: its facets, of the points moved by at most `joggle` (absolute).
#[derive(Clone, Debug, PartialEq)]
pub struct Hull {
    pub facets: Vec<HullFacet>,
    pub joggle: f64,
}

/// Why there is no hull.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoHull {
    /// The points do not span six dimensions (or are fewer than seven).
    Flat,
    /// The arithmetic failed at every joggle tried: the hull cannot be trusted.
    Failed,
}

/// The convex hull of six-dimensional points by quickhull, as its facets. The points
/// are joggled (see the module docs) and the hull is checked: every point inside every
/// facet; when the check fails, the hull is computed again with a joggle ten times
/// larger, up to [`MAX_JOGGLE`].
pub fn convex_hull(points: &[Wrench]) -> Result<Hull, NoHull> {
    let scale = points.iter().map(norm).fold(0.0, f64::max);
    if points.len() < 7 || !scale.is_finite() || scale == 0.0 {
        return Err(NoHull::Flat);
    }
    if points.len() >= 1 << RIDGE_BITS {
        return Err(NoHull::Failed);
    }
    // Flat or not is a property of the points themselves, decided before the joggle.
    let simplex = first_simplex(points, FLAT * scale)?;
    let mut joggle = JOGGLE;
    while joggle <= MAX_JOGGLE {
        let p: Vec<Wrench> = points
            .iter()
            .enumerate()
            .map(|(i, w)| std::array::from_fn(|k| w[k] + joggle * scale * jitter(i, k)))
            .collect();
        match quickhull(&p, &simplex, PLANE * scale) {
            Ok(facets)
                if facets
                    .iter()
                    .all(|f| p.iter().all(|x| dot(&f.normal, x) - f.offset <= CHECK * scale)) =>
            {
                return Ok(Hull {
                    facets,
                    joggle: joggle * scale,
                });
            }
            _ => joggle *= 10.0,
        }
    }
    Err(NoHull::Failed)
}

/// Seven points to start from: each next one the point farthest from the affine hull
/// of those before it; `Flat` when that is within `flat`.
fn first_simplex(p: &[Wrench], flat: f64) -> Result<Vec<u32>, NoHull> {
    let first = (0..p.len())
        .max_by(|&a, &b| norm(&p[a]).total_cmp(&norm(&p[b])))
        .ok_or(NoHull::Flat)?;
    let mut simplex = vec![first as u32];
    let mut basis: Vec<Wrench> = Vec::new();
    while simplex.len() < 7 {
        let (best, dist) = (0..p.len())
            .map(|i| (i, norm(&reject(sub(&p[i], &p[first]), &basis))))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .ok_or(NoHull::Flat)?;
        if dist <= flat {
            return Err(NoHull::Flat);
        }
        let e = reject(sub(&p[best], &p[first]), &basis);
        basis.push(e.map(|x| x / dist));
        simplex.push(best as u32);
    }
    Ok(simplex)
}

/// A hull being built by quickhull: the points and its facets (dead ones kept, so
/// that ids stay put), each linked to its six neighbours.
struct Quickhull<'p> {
    p: &'p [Wrench],
    /// Nearer a facet's plane than this is on it.
    plane: f64,
    /// A point inside the hull (the first simplex's centroid).
    interior: Wrench,
    facets: Vec<Facet>,
    /// [`Quickhull::cone`]'s table of the ridges through the eye (kept between steps).
    links: Vec<(u128, u32, u8)>,
}

/// An empty slot of the links table: no packed key (at most 100 bits) is this.
const EMPTY_KEY: u128 = u128::MAX;

impl Quickhull<'_> {
    /// The facet through `vertices` (sorted), facing away from the interior; `None`
    /// when they are flat to rounding.
    fn make(&self, vertices: [u32; 6]) -> Option<Facet> {
        let p = self.p;
        let o = &p[vertices[0] as usize];
        let mut basis = [[0.0; 6]; 5];
        for (k, &v) in vertices[1..].iter().enumerate() {
            let e = reject(sub(&p[v as usize], o), &basis[..k]);
            let l = norm(&e);
            if l <= self.plane {
                return None;
            }
            basis[k] = e.map(|x| x / l);
        }
        // Out: away from the interior point.
        let n = reject(sub(o, &self.interior), &basis);
        let l = norm(&n);
        if l <= self.plane {
            return None;
        }
        let normal = n.map(|x| x / l);
        Some(Facet {
            vertices,
            neighbours: [NONE; 6],
            normal,
            offset: dot(&normal, o),
            outside: Vec::new(),
            alive: true,
            seen: 0,
        })
    }

    /// Adds the facet through `vertices` (its neighbours not linked yet).
    fn add(&mut self, vertices: [u32; 6]) -> Result<u32, NoHull> {
        let f = self.make(vertices).ok_or(NoHull::Failed)?;
        self.facets.push(f);
        Ok(self.facets.len() as u32 - 1)
    }

    /// Puts each of `points` in the outside set of the first of `candidates` it is
    /// beyond.
    fn assign(&mut self, candidates: &[u32], points: &[u32]) {
        for &i in points {
            let x = &self.p[i as usize];
            if let Some(&f) = candidates.iter().find(|&&f| {
                let f = &self.facets[f as usize];
                dot(&f.normal, x) - f.offset > self.plane
            }) {
                self.facets[f as usize].outside.push(i);
            }
        }
    }

    /// The facets `eye` (point `x`) sees, by a walk over neighbours from `start`
    /// (marked seen at `step`), and the horizon: each ridge between one of them and
    /// the rest, as (the visible facet, the slot of the vertex the ridge leaves out).
    fn visible(&mut self, start: u32, x: &Wrench, step: usize) -> Result<(Vec<u32>, Vec<(u32, usize)>), NoHull> {
        let mut visible = vec![start];
        self.facets[start as usize].seen = step;
        let mut horizon = Vec::new();
        let mut k = 0;
        while k < visible.len() {
            let f = visible[k];
            k += 1;
            for slot in 0..6 {
                let other = self.facets[f as usize].neighbours[slot];
                if other == NONE || !self.facets[other as usize].alive {
                    return Err(NoHull::Failed);
                }
                let g = &mut self.facets[other as usize];
                if dot(&g.normal, x) - g.offset > self.plane {
                    if g.seen != step {
                        g.seen = step;
                        visible.push(other);
                    }
                } else {
                    horizon.push((f, slot));
                }
            }
        }
        Ok((visible, horizon))
    }

    /// Removes the `visible` facets; their outside points but `eye` are returned,
    /// orphaned.
    fn remove(&mut self, visible: &[u32], eye: u32) -> Vec<u32> {
        let mut orphans = Vec::new();
        for &f in visible {
            let facet = &mut self.facets[f as usize];
            facet.alive = false;
            orphans.extend(facet.outside.drain(..).filter(|&i| i != eye));
        }
        orphans
    }

    /// The cone from `eye` over the `horizon`: a facet through each horizon ridge and
    /// the eye, linked to the facet beyond that ridge and to each other (two new
    /// facets share each ridge through the eye; any other count means rounding broke
    /// the hull's structure).
    fn cone(&mut self, horizon: &[(u32, usize)], eye: u32) -> Result<Vec<u32>, NoHull> {
        let mut created = Vec::with_capacity(horizon.len());
        // The ridges through the eye, by their other four vertices packed, in an
        // open-addressing table: each new facet's five meet the other facet on them.
        let bits = (10 * horizon.len()).max(2).next_power_of_two().trailing_zeros();
        let mask = (1usize << bits) - 1;
        self.links.clear();
        self.links.resize(1 << bits, (EMPTY_KEY, NONE, 0));
        let mut open = 0usize;
        for &(f, slot) in horizon {
            let (old, beyond) = {
                let facet = &self.facets[f as usize];
                (facet.vertices, facet.neighbours[slot])
            };
            // The ridge's vertices (sorted, as the facet's) with the eye put in order.
            let mut v = [0u32; 6];
            let mut j = 0;
            let mut at_eye = 5;
            for (k, &x) in old.iter().enumerate() {
                if k == slot {
                    continue;
                }
                if at_eye == 5 && eye < x {
                    at_eye = j;
                    v[j] = eye;
                    j += 1;
                }
                v[j] = x;
                j += 1;
            }
            v[at_eye] = eye;
            let id = self.add(v)?;
            self.facets[id as usize].neighbours[at_eye] = beyond;
            let back = self.facets[beyond as usize]
                .neighbours
                .iter()
                .position(|&n| n == f)
                .ok_or(NoHull::Failed)?;
            self.facets[beyond as usize].neighbours[back] = id;
            for k in (0..6).filter(|&k| k != at_eye) {
                let key = pack(
                    v.iter()
                        .enumerate()
                        .filter(|&(i, _)| i != k && i != at_eye)
                        .map(|(_, &x)| x),
                );
                let mut h =
                    ((key as u64 ^ (key >> 64) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - bits)) as usize;
                loop {
                    let (e, other, other_slot) = self.links[h];
                    if e == EMPTY_KEY {
                        self.links[h] = (key, id, k as u8);
                        open += 1;
                        break;
                    }
                    if e == key {
                        // A third facet on this ridge: rounding broke the structure.
                        if other == NONE {
                            return Err(NoHull::Failed);
                        }
                        self.facets[id as usize].neighbours[k] = other;
                        self.facets[other as usize].neighbours[other_slot as usize] = id;
                        self.links[h].1 = NONE;
                        open -= 1;
                        break;
                    }
                    h = (h + 1) & mask;
                }
            }
            created.push(id);
        }
        if open != 0 {
            return Err(NoHull::Failed);
        }
        Ok(created)
    }

    /// Whether the hull is closed: every live facet's neighbours are live and lead
    /// back to it.
    fn closed(&self) -> bool {
        self.facets.iter().enumerate().filter(|(_, f)| f.alive).all(|(i, f)| {
            f.neighbours.iter().all(|&g| {
                g != NONE && self.facets[g as usize].alive && self.facets[g as usize].neighbours.contains(&(i as u32))
            })
        })
    }
}

/// Quickhull from `simplex` on points in general position; `Failed` when the
/// arithmetic breaks the hull's structure.
fn quickhull(p: &[Wrench], simplex: &[u32], plane: f64) -> Result<Vec<HullFacet>, NoHull> {
    let mut interior = [0.0; 6];
    for &v in simplex {
        for k in 0..6 {
            interior[k] += p[v as usize][k] / 7.0;
        }
    }
    let mut hull = Quickhull {
        p,
        plane,
        interior,
        facets: Vec::new(),
        links: Vec::new(),
    };
    for skip in 0..7 {
        let mut v = [0u32; 6];
        let mut j = 0;
        for (k, &x) in simplex.iter().enumerate() {
            if k != skip {
                v[j] = x;
                j += 1;
            }
        }
        v.sort_unstable();
        hull.add(v)?;
    }
    // Facet `s` leaves out simplex vertex `s`: across the ridge that leaves out its
    // vertex simplex[t] lies facet t.
    for f in 0..7 {
        let vertices = hull.facets[f].vertices;
        for (k, v) in vertices.iter().enumerate() {
            let t = simplex.iter().position(|x| x == v).expect("a simplex vertex");
            hull.facets[f].neighbours[k] = t as u32;
        }
    }
    let all: Vec<u32> = (0..p.len() as u32).filter(|i| !simplex.contains(i)).collect();
    let initial: Vec<u32> = (0..hull.facets.len() as u32).collect();
    hull.assign(&initial, &all);

    let mut pending: Vec<u32> = initial;
    // Each point is added once at most, so this ends; the bound only guards the
    // arithmetic.
    let mut steps = 0usize;
    while let Some(start) = pending.pop() {
        let f = &hull.facets[start as usize];
        if !f.alive || f.outside.is_empty() {
            continue;
        }
        steps += 1;
        if steps > 4 * p.len() {
            return Err(NoHull::Failed);
        }
        // The outside point farthest beyond the facet.
        let eye = f
            .outside
            .iter()
            .map(|&i| (i, dot(&f.normal, &p[i as usize])))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("not empty")
            .0;
        let (visible, horizon) = hull.visible(start, &p[eye as usize], steps)?;
        let orphans = hull.remove(&visible, eye);
        let created = hull.cone(&horizon, eye)?;
        hull.assign(&created, &orphans);
        pending.extend(
            created
                .iter()
                .copied()
                .filter(|&f| !hull.facets[f as usize].outside.is_empty()),
        );
    }
    if !hull.closed() {
        return Err(NoHull::Failed);
    }
    Ok(hull
        .facets
        .into_iter()
        .filter(|f| f.alive)
        .map(|f| HullFacet {
            vertices: f.vertices,
            normal: f.normal,
            offset: f.offset,
        })
        .collect())
}
