//! A rigged hand's own skin read against the object: posed by linear blend skinning
//! (as glTF viewers and Blender pose it), probed at its vertices and at its
//! triangles' centroids (posed, the mean of the posed corners): how deep it reaches
//! in, where it touches and by which opposition group, and the force closure of its
//! contacts. Synthesis settles a rig's grasps on it ([`crate::optimize::skin`]);
//! `quality` measures a rig's grasps with it.
//!
//! # Reading fast, reading the same
//! A reading answers what a query of every probed point would (tested against that,
//! `tests/hand.rs`), with far fewer queries. The points are grouped by the bone that
//! carries them into clusters ([`CLUSTER_M`] cells of the reference pose) and the
//! clusters into groups ([`GROUP_M`] cells): one signed-distance query at a group's
//! bounding sphere, and then at a cluster's, settles all of its points when they are
//! out of reach or wholly outside and farther than the contact tolerance; a point is
//! queried only when its bound leaves it near. Each cluster's touch is kept
//! ([`Touch`]), so a posture that moves one digit re-reads only the clusters that
//! digit's joints move.

use std::collections::BTreeMap;

use glam::Vec3;
use serde::Serialize;

use crate::hand::gltf_hand::SkinnedMesh;
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::Surface;
use crate::mesh::centre::Extent;
use crate::metric::MetricConfig;
use crate::metric::epsilon::{CONE_EDGES, Contact, epsilon};

/// How far (metres) a skin point is looked for the object: deeper or farther is
/// neither touching nor measured.
pub const REACH_M: f32 = 0.05;
/// A digit's skin touches when its nearest point is within this of the object.
pub const TOUCH_M: f32 = 0.0005;
/// A cluster's cell size (metres, in the skin's reference pose): a cluster stays
/// within about this of its centre when posed, as it rides (nearly) one bone.
pub const CLUSTER_M: f32 = 0.01;
/// A group's cell size (metres, in the reference pose).
pub const GROUP_M: f32 = 0.04;
/// A contact patch's cell size (metres, in the reference pose): the skin's force
/// closure counts one contact per patch of one bone in contact, at its point nearest
/// the surface.
pub const PATCH_M: f32 = 0.02;
/// The most contacts the skin's force closure is computed from (its cost grows fast
/// with their number): the patches' contacts spread farthest apart ([`spread`]).
pub const MAX_CONTACTS: usize = 16;

/// The probed points of a skin in clusters and groups (see the module notes).
#[derive(Clone, Debug)]
pub struct SkinProbe<'a> {
    pub skin: &'a SkinnedMesh,
    /// Probed points (vertex `i`, or the centroid of triangle `i - vertices`) grouped
    /// by carrying bone and by [`CLUSTER_M`] cell of the reference pose.
    clusters: Vec<Cluster>,
    /// The clusters grouped by carrying bone and [`GROUP_M`] cell.
    groups: Vec<Group>,
    /// How many contact patches ([`PATCH_M`]) the clusters make.
    patches: usize,
}

/// A cell of the reference pose on one bone (`None`: the palm).
type Cell = (Option<usize>, [i32; 3]);

#[derive(Clone, Debug)]
struct Cluster {
    /// The posture joint that carries it (`None`: the palm).
    bone: Option<usize>,
    points: Vec<u32>,
    /// The digits (bit per digit) whose motion moves any of its points.
    moved_by: u8,
    /// The contact patch it belongs to (an index).
    patch: usize,
}

#[derive(Clone, Debug, Default)]
struct Group {
    clusters: Vec<usize>,
    /// The digits whose motion moves any of its clusters.
    moved_by: u8,
}

/// At most `n` of `contacts` (each with its gap), spread apart as force closure sees
/// them: the nearest the surface first, then each time the one farthest from those
/// taken, by the squared distance of their points over the object's radius `r` plus
/// that of their normals: which way a contact pushes matters to force closure as much
/// as where it is.
fn spread(mut contacts: Vec<(f32, Contact)>, n: usize, r: f32) -> Vec<Contact> {
    if contacts.len() <= n {
        return contacts.into_iter().map(|(_, c)| c).collect();
    }
    let apart = |a: &Contact, b: &Contact| {
        a.point.distance_squared(b.point) / (r * r).max(f32::MIN_POSITIVE) + a.normal.distance_squared(b.normal)
    };
    contacts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut taken = vec![contacts[0].1];
    let mut far: Vec<f32> = contacts.iter().map(|(_, c)| apart(c, &taken[0])).collect();
    while taken.len() < n {
        let (k, _) = far
            .iter()
            .enumerate()
            .fold((0, -1.0), |best, (k, &d)| if d > best.1 { (k, d) } else { best });
        let c = contacts[k].1;
        taken.push(c);
        for (d, (_, o)) in far.iter_mut().zip(&contacts) {
            *d = d.min(apart(o, &c));
        }
    }
    taken
}

/// What the posed skin meets.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SkinReading {
    /// How deep the skin's deepest probed point is inside the object (metres; 0 when
    /// none is inside).
    pub depth_m: f32,
    /// Probed points within the contact tolerance of the surface (and no deeper than
    /// the allowance).
    pub contacts: usize,
    /// Opposition groups with a contact: thumb, fingers, palm.
    pub groups: u32,
    /// The Ferrari–Canny epsilon of the skin's contacts: each patch of skin in contact
    /// ([`PATCH_M`] across, on one bone) at its point nearest the surface, at most
    /// [`MAX_CONTACTS`] of them spread apart.
    pub epsilon: f64,
    /// Per digit, the gap of its nearest skin point (metres, up to [`REACH_M`]): exact
    /// within the contact tolerance, beyond it a lower bound.
    #[serde(skip)]
    pub digit_gap: [f32; 5],
    /// The part that carries the deepest point (`Some(digit)`, `None`: the palm).
    #[serde(skip)]
    pub deepest: Option<Option<usize>>,
}

impl SkinReading {
    /// No deeper than the allowance, at least 3 contacts from at least 2 groups.
    pub fn is_sound(&self, config: &MetricConfig) -> bool {
        !config.penetrates(self.depth_m)
            && self.contacts >= crate::metric::MIN_CONTACTS as usize
            && self.groups >= crate::metric::MIN_CONTACT_GROUPS
    }
}

impl<'a> SkinProbe<'a> {
    pub fn new(skin: &'a SkinnedMesh) -> SkinProbe<'a> {
        // Per vertex: the posture joint carrying most of its weight (`None`: the palm),
        // and the digits whose motion moves it at all.
        let follows = |j: u16| skin.follows.get(j as usize).copied().flatten();
        let owner: Vec<Option<usize>> = skin
            .joints
            .iter()
            .zip(&skin.weights)
            .map(|(js, ws)| {
                let best = (0..4).max_by(|&p, &q| ws[p].total_cmp(&ws[q])).unwrap_or(0);
                follows(js[best])
            })
            .collect();
        let moved_by: Vec<u8> = skin
            .joints
            .iter()
            .zip(&skin.weights)
            .map(|(js, ws)| {
                (0..4)
                    .filter(|&k| ws[k] > 0.0)
                    .filter_map(|k| follows(js[k]))
                    .fold(0u8, |m, j| m | 1 << (j / 3))
            })
            .collect();
        let centroid = |t: &[u32; 3]| t.iter().map(|&v| skin.positions[v as usize]).sum::<Vec3>() / 3.0;
        let mut cells: BTreeMap<Cell, (Vec<u32>, u8)> = BTreeMap::new();
        let points = skin
            .positions
            .iter()
            .zip(&owner)
            .zip(&moved_by)
            .map(|((p, o), m)| (*p, *o, *m))
            .chain(skin.triangles.iter().map(|t| {
                let m = t.iter().fold(0, |m, &v| m | moved_by[v as usize]);
                (centroid(t), owner[t[0] as usize], m)
            }));
        for (i, (p, bone, m)) in points.enumerate() {
            let cell = (p / CLUSTER_M).floor().as_ivec3().to_array();
            let entry = cells.entry((bone, cell)).or_default();
            entry.0.push(i as u32);
            entry.1 |= m;
        }
        let mut patches: BTreeMap<Cell, usize> = BTreeMap::new();
        let mut groups: BTreeMap<Cell, Group> = BTreeMap::new();
        let clusters = cells
            .into_iter()
            .enumerate()
            .map(|(k, ((bone, cell), (points, moved_by)))| {
                let corner = glam::IVec3::from_array(cell).as_vec3() * CLUSTER_M;
                let key = |size: f32| (bone, (corner / size).floor().as_ivec3().to_array());
                let next = patches.len();
                let patch = *patches.entry(key(PATCH_M)).or_insert(next);
                let group = groups.entry(key(GROUP_M)).or_default();
                group.clusters.push(k);
                group.moved_by |= moved_by;
                Cluster {
                    bone,
                    points,
                    moved_by,
                    patch,
                }
            })
            .collect();
        SkinProbe {
            skin,
            clusters,
            groups: groups.into_values().collect(),
            patches: patches.len(),
        }
    }

    /// The skin of `posture` and `wrist` read against the object.
    pub fn read(
        &self,
        surface: &Surface,
        extent: &Extent,
        hand: &Hand,
        posture: &Posture,
        wrist: &WristPose,
        config: &MetricConfig,
    ) -> SkinReading {
        let touch = self.touch(surface, hand, posture, wrist, config, None);
        self.reading_with_epsilon(&touch, extent, config)
    }

    /// The reading of a touch with its force closure.
    pub fn reading_with_epsilon(&self, touch: &Touch, extent: &Extent, config: &MetricConfig) -> SkinReading {
        let (mut out, contacts) = self.reading(touch);
        let contacts = spread(contacts, MAX_CONTACTS, extent.radius);
        out.epsilon = epsilon(&contacts, extent.centre, extent.radius, config.friction, CONE_EDGES);
        out
    }

    /// What each cluster of the posed skin touches: all of them, or with `since`
    /// (an earlier touch and a digit), only those that digit's motion moves, the others
    /// taken from the earlier touch (for a posture that differs from its posture in
    /// that digit's joints only, and the same wrist).
    pub fn touch(
        &self,
        surface: &Surface,
        hand: &Hand,
        posture: &Posture,
        wrist: &WristPose,
        config: &MetricConfig,
        since: Option<(&Touch, usize)>,
    ) -> Touch {
        let mut posed = self.skin.pose(hand, posture, wrist);
        for t in &self.skin.triangles {
            posed.push(t.iter().map(|&v| posed[v as usize]).sum::<Vec3>() / 3.0);
        }
        let far = ClusterTouch {
            gap: REACH_M,
            ..ClusterTouch::default()
        };
        let mut clusters = match since {
            Some((before, _)) => before.clusters.clone(),
            None => vec![far; self.clusters.len()],
        };
        let near = config.contact_tolerance_m.max(TOUCH_M);
        for group in &self.groups {
            if let Some((_, d)) = since
                && group.moved_by & (1 << d) == 0
            {
                continue;
            }
            // One query for the group: wholly out of reach, or wholly outside and
            // farther than `near`, its clusters have nothing to report.
            let (centre, radius) = bound(
                group
                    .clusters
                    .iter()
                    .flat_map(|&k| &self.clusters[k].points)
                    .map(|&i| posed[i as usize]),
            );
            let skip = match surface.signed_distance_within(centre, REACH_M + radius) {
                None => Some(REACH_M),
                Some(c) if c.distance - radius > near => Some(c.distance - radius),
                Some(_) => None,
            };
            for &k in &group.clusters {
                let cluster = &self.clusters[k];
                clusters[k] = match (skip, since) {
                    (Some(gap), _) => ClusterTouch { gap, ..far },
                    (None, Some((_, d))) if cluster.moved_by & (1 << d) == 0 => continue,
                    (None, _) => cluster.touch(surface, &posed, config),
                };
            }
        }
        Touch { clusters }
    }

    /// The reading of a touch (`epsilon` NaN: the force closure costs most of a
    /// reading), and the contacts of the skin: each patch's ([`PATCH_M`]) nearest, with
    /// its |distance| from the surface.
    pub fn reading(&self, touch: &Touch) -> (SkinReading, Vec<(f32, Contact)>) {
        let mut out = SkinReading {
            epsilon: f64::NAN,
            digit_gap: [REACH_M; 5],
            ..SkinReading::default()
        };
        // Each patch's contact nearest the surface.
        let mut nearest: Vec<Option<(f32, Contact)>> = vec![None; self.patches];
        let mut groups = [false; 3];
        for (cluster, t) in self.clusters.iter().zip(&touch.clusters) {
            let owner = cluster.bone.map(|j| j / 3);
            if t.depth > out.depth_m {
                out.depth_m = t.depth;
                out.deepest = Some(owner);
            }
            if let Some(d) = owner {
                out.digit_gap[d] = out.digit_gap[d].min(t.gap);
            }
            if t.contacts > 0 {
                out.contacts += t.contacts;
                groups[match owner {
                    Some(4) => 0,
                    Some(_) => 1,
                    None => 2,
                }] = true;
            }
            if let Some((g, c)) = t.nearest
                && nearest[cluster.patch].is_none_or(|(d, _)| g < d)
            {
                nearest[cluster.patch] = Some((g, c));
            }
        }
        out.groups = groups.iter().filter(|&&g| g).count() as u32;
        (out, nearest.into_iter().flatten().collect())
    }
}

/// What the posed skin touches, cluster by cluster ([`SkinProbe::touch`]).
#[derive(Clone, Debug)]
pub struct Touch {
    clusters: Vec<ClusterTouch>,
}

/// What one cluster's points touch.
#[derive(Clone, Copy, Debug, Default)]
struct ClusterTouch {
    /// The depth of its deepest point inside the object (0: none inside).
    depth: f32,
    /// Its nearest point's gap (0 when inside; up to [`REACH_M`]; a lower bound beyond
    /// the contact tolerance).
    gap: f32,
    /// Points in contact: within the contact tolerance, no deeper than the allowance.
    contacts: usize,
    /// The contact nearest the surface, and its |distance|.
    nearest: Option<(f32, Contact)>,
}

/// A sphere about `points`: their bounding box's centre, and the farthest's distance.
fn bound(points: impl Iterator<Item = Vec3> + Clone) -> (Vec3, f32) {
    let (lo, hi) = points
        .clone()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        });
    let centre = 0.5 * (lo + hi);
    (centre, points.map(|p| p.distance(centre)).fold(0.0, f32::max))
}

impl Cluster {
    fn touch(&self, surface: &Surface, posed: &[Vec3], config: &MetricConfig) -> ClusterTouch {
        let mut out = ClusterTouch {
            gap: REACH_M,
            ..ClusterTouch::default()
        };
        // Within this of the object a point may be inside, or in contact.
        let near = config.contact_tolerance_m.max(TOUCH_M);
        let (centre, radius) = bound(self.points.iter().map(|&i| posed[i as usize]));
        // One query for the cluster: wholly out of reach, or wholly outside and farther
        // than `near` (then each point's gap is at least the centre's less the radius),
        // it has nothing to report point by point.
        let Some(c) = surface.signed_distance_within(centre, REACH_M + radius) else {
            return out;
        };
        if c.distance - radius > near {
            out.gap = out.gap.min(c.distance - radius);
            return out;
        }
        for &i in &self.points {
            let p = posed[i as usize];
            // The centre's closest point bounds the point's distance: no nearer than
            // the centre's less their separation (so, outside and farther than
            // `near`, it has nothing to report), no farther than that surface point.
            let least = c.distance - p.distance(centre);
            if least > near {
                out.gap = out.gap.min(least);
                continue;
            }
            let most = p.distance(c.closest.point);
            let Some(sd) = surface.signed_distance_within(p, (most + 1e-5).min(REACH_M)) else {
                continue;
            };
            let s = sd.distance;
            out.depth = out.depth.max(-s);
            out.gap = out.gap.min(s.max(0.0));
            if s.abs() <= config.contact_tolerance_m && !config.penetrates(-s) {
                out.contacts += 1;
                if out.nearest.is_none_or(|(d, _)| s.abs() < d) {
                    // The object pushes back along its surface's outward normal; the
                    // hand presses along the inward one.
                    out.nearest = Some((s.abs(), Contact::new(sd.closest.point, -sd.closest.normal)));
                }
            }
        }
        out
    }
}
