//! What a library run did, as `summary.json` says it (written by [`super::bulk`],
//! shown by [`super::report`]).

#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Summary {
    pub objects: usize,
    pub synthesized: usize,
    pub already_done: usize,
    pub failed: usize,
    pub grasps: usize,
    pub sound_grasps: usize,
    /// Of those, the grasps in force closure.
    pub force_closure_grasps: usize,
    /// With `--quality`, the grasps that hold in the physics test, and the library's
    /// measures (means, medians, spreads and shares over every grasp; diversity over
    /// them all).
    pub hold_grasps: Option<usize>,
    pub quality: Option<crate::quality::set::SetQuality>,
    /// With `--quality`, the same measures per object (by its path as the records
    /// name it), diversity over that object's grasps.
    pub quality_by_object: Option<std::collections::BTreeMap<String, crate::quality::set::SetQuality>>,
    /// Quartiles of M over the library's grasps: min, 25%, median, 75%, max.
    pub m_quartiles: Vec<f64>,
    pub seconds: f64,
    pub grasps_per_s: f64,
    /// GPU devices the run opened: one for the whole library, shared by its objects'
    /// evaluators and thumbnails ([`crate::gpu::GpuContext::shared`]); none on the CPU
    /// without thumbnails. A merge opens none.
    pub gpu_devices_opened: usize,
    pub failures: Vec<(String, String)>,
    /// The grasps asked for (per object times the objects), and every object that
    /// has fewer: after [`crate::optimize::synth::MAX_ROUNDS`] rounds of search at
    /// most, no more met `--require`. A merge knows neither (0, empty).
    pub asked: usize,
    pub shortfalls: Vec<Shortfall>,
}

/// An object with fewer grasps than asked for.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Shortfall {
    pub object: String,
    pub asked: usize,
    pub made: usize,
    /// Rounds of search run (unknown for objects of older runs).
    pub rounds: Option<usize>,
}

/// The min, quartiles and max of the finite values (the lower of two middle values).
pub fn quartiles(mut v: Vec<f64>) -> Option<[f64; 5]> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(std::array::from_fn(|q| v[(q * (v.len() - 1)) / 4]))
}
