//! NumPy `.npy` export (format version 1.0) of a library's postures, wrist poses and
//! metrics, for Python users: `numpy.load("postures.npy")`.

use std::path::Path;

use super::atomic::write_atomically;
use super::records::GraspRecord;

/// The metric columns of `metrics.npy`, in order: the record's `metric` fields, its
/// `epsilon` (the Ferrari–Canny epsilon of its contacts), then with `--quality` its
/// `quality` measures (NaN without): depth, volume, the mean simulation displacement
/// over the six directions, and hold (1 or 0).
pub const METRIC_COLUMNS: [&str; 16] = [
    "total",
    "distance",
    "angle",
    "penetration",
    "penetrating",
    "max_penetration_m",
    "contacts",
    "contact_groups",
    "pairs_in_cone",
    "stable_pairs",
    "log_density",
    "epsilon",
    "penetration_depth_m",
    "penetration_volume_cm3",
    "sim_displacement_m",
    "hold",
];

/// A little-endian f32 array of `shape` as `.npy` bytes.
pub fn npy_f32(shape: &[usize], data: &[f32]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut header = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': {shape}, }}");
    // Magic (6) + version (2) + header length (2) + header, padded with spaces to a
    // multiple of 64 and ended by a newline.
    let total = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - total % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 4 * data.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// Writes `postures.npy` (N x 45), `wrists.npy` (N x 6: rotation exponential map,
/// translation in metres) and `metrics.npy` (N x 16, [`METRIC_COLUMNS`]; a missing
/// number is NaN) into `dir`.
pub fn export(dir: &Path, records: &[GraspRecord]) -> anyhow::Result<()> {
    let n = records.len();
    let postures: Vec<f32> = records.iter().flat_map(|r| r.posture.iter().copied()).collect();
    let wrists: Vec<f32> = records
        .iter()
        .flat_map(|r| {
            r.wrist
                .rotation
                .to_array()
                .into_iter()
                .chain(r.wrist.translation.to_array())
        })
        .collect();
    let metrics: Vec<f32> = records
        .iter()
        .flat_map(|r| {
            let m = r.extra.get("metric");
            let q = r.extra.get("quality");
            METRIC_COLUMNS.map(|c| {
                let number = match c {
                    "epsilon" => r.extra.get(c).and_then(|v| v.as_f64()),
                    "penetration_depth_m" | "penetration_volume_cm3" => {
                        q.and_then(|q| q.get(c)).and_then(|v| v.as_f64())
                    }
                    "sim_displacement_m" => q
                        .and_then(|q| q.get(c))
                        .and_then(|v| v.as_array())
                        .map(|d| d.iter().filter_map(|x| x.as_f64()).sum::<f64>() / d.len().max(1) as f64),
                    "hold" => q
                        .and_then(|q| q.get(c))
                        .and_then(|v| v.as_bool())
                        .map(|b| b as u8 as f64),
                    _ => m.and_then(|m| m.get(c)).and_then(|v| v.as_f64()),
                };
                number.map_or(f32::NAN, |v| v as f32)
            })
        })
        .collect();
    write_atomically(&dir.join("postures.npy"), &npy_f32(&[n, 45], &postures))?;
    write_atomically(&dir.join("wrists.npy"), &npy_f32(&[n, 6], &wrists))?;
    write_atomically(&dir.join("metrics.npy"), &npy_f32(&[n, METRIC_COLUMNS.len()], &metrics))?;
    Ok(())
}
