//! A rigged hand's own skin read against the object: posed by linear blend skinning
//! (as glTF viewers and Blender pose it), probed at its vertices and at its
//! triangles' centroids (posed, the mean of the posed corners): how deep it reaches
//! in, where it touches and by which opposition group, and the force closure of its
//! contacts. Synthesis settles a rig's grasps on it ([`crate::optimize::skin`]);
//! `quality` measures a rig's grasps with it.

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

/// Which part of the hand carries each skin vertex: the digit of the posture joint
/// that carries most of its weight, or the palm.
#[derive(Clone, Debug)]
pub struct SkinProbe<'a> {
    pub skin: &'a SkinnedMesh,
    /// Per vertex: the posture joint whose segment carries it, or `None` for the palm
    /// (the wrist and the metacarpals).
    owner: Vec<Option<usize>>,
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
    /// The Ferrari–Canny epsilon of the skin's contacts (each bone's nearest point).
    pub epsilon: f64,
    /// Per digit, the gap of its nearest skin point (metres, up to [`REACH_M`]).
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
        let owner = skin
            .joints
            .iter()
            .zip(&skin.weights)
            .map(|(js, ws)| {
                let best = (0..4).max_by(|&p, &q| ws[p].total_cmp(&ws[q])).unwrap_or(0);
                skin.follows.get(js[best] as usize).copied().flatten()
            })
            .collect();
        SkinProbe { skin, owner }
    }

    /// The probed points of the posed skin: every vertex, then every triangle's
    /// centroid, each with the part that carries it.
    fn points(&self, posed: &[Vec3]) -> impl Iterator<Item = (Vec3, Option<usize>)> + '_ {
        let vertices = posed.to_vec();
        let centroids: Vec<(Vec3, Option<usize>)> = self
            .skin
            .triangles
            .iter()
            .map(|t| {
                let c = (vertices[t[0] as usize] + vertices[t[1] as usize] + vertices[t[2] as usize]) / 3.0;
                (c, self.owner[t[0] as usize])
            })
            .collect();
        vertices.into_iter().zip(self.owner.iter().copied()).chain(centroids)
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
        let posed = self.skin.pose(hand, posture, wrist);
        let mut out = SkinReading {
            digit_gap: [REACH_M; 5],
            ..SkinReading::default()
        };
        // Per carrying segment (15, then the palm): its nearest contact.
        let mut nearest: [Option<(f32, Contact)>; 16] = [None; 16];
        let mut groups = [false; 3];
        for (p, bone) in self.points(&posed) {
            let owner = bone.map(|j| j / 3);
            let Some(sd) = surface.signed_distance_within(p, REACH_M) else {
                continue;
            };
            let s = sd.distance;
            if -s > out.depth_m {
                out.depth_m = -s;
                out.deepest = Some(owner);
            }
            if let Some(d) = owner {
                out.digit_gap[d] = out.digit_gap[d].min(s.max(0.0));
            }
            if s.abs() <= config.contact_tolerance_m && !config.penetrates(-s) {
                out.contacts += 1;
                let group = match owner {
                    Some(4) => 0,
                    Some(_) => 1,
                    None => 2,
                };
                groups[group] = true;
                let slot = bone.unwrap_or(15);
                if nearest[slot].is_none_or(|(d, _)| s.abs() < d) {
                    // The object pushes back along its surface's outward normal; the
                    // hand presses along the inward one.
                    nearest[slot] = Some((s.abs(), Contact::new(sd.closest.point, -sd.closest.normal)));
                }
            }
        }
        out.groups = groups.iter().filter(|&&g| g).count() as u32;
        let contacts: Vec<Contact> = nearest.iter().flatten().map(|(_, c)| *c).collect();
        out.epsilon = epsilon(&contacts, extent.centre, extent.radius, config.friction, CONE_EDGES);
        out
    }
}
