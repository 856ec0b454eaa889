//! Data-glove joint angles (CSV with a header) and a mapping file that says what each
//! column measures: the joint, the anatomical axis (flexion, abduction, twist), and
//! how the glove's calibration relates to the hand's angles:
//! `angle (radians) = sign x scale x (value - offset)`. Angles of one joint become its
//! exponential map along the hand's anatomical axes (`Σ angle x axis`). Columns that
//! map to nothing are listed in the report and ignored.
//!
//! The mapping for the CyberGlove recordings of West & Hogan (`../shared/data/
//! cyberglove_reach_to_grasp`) ships as `assets/mappings/cyberglove-reach-to-grasp.json`.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{
    Demonstrations, ImportError, ImportReport, column_index, csv_reader, file_error, headers, line_error, number,
    read_text, rows,
};
use crate::hand::{Hand, JOINT_COUNT, JOINT_NAMES, POSTURE_LEN};

pub const MAPPING_FORMAT: &str = "graspforge-glove-mapping";
pub const MAPPING_VERSION: u32 = 1;

/// The shipped CyberGlove mapping.
pub const CYBERGLOVE_MAPPING: &str = include_str!("../../../assets/mappings/cyberglove-reach-to-grasp.json");

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    Flexion,
    Abduction,
    Twist,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColumnMapping {
    pub column: String,
    pub joint: String,
    pub axis: Axis,
    #[serde(default = "one")]
    pub sign: f64,
    #[serde(default)]
    pub offset: f64,
    #[serde(default = "one")]
    pub scale: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GloveMapping {
    pub format: String,
    pub version: u32,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub notes: Vec<String>,
    /// Columns whose values, together, name a trial; a change starts a new sequence.
    #[serde(default)]
    pub sequence_columns: Vec<String>,
    /// A time column; time going backwards starts a new sequence.
    #[serde(default)]
    pub time_column: Option<String>,
    pub columns: Vec<ColumnMapping>,
}

impl GloveMapping {
    pub fn parse(text: &str, path: &Path) -> Result<GloveMapping, ImportError> {
        let m: GloveMapping =
            serde_json::from_str(text).map_err(|e| file_error(path, format!("not a glove mapping: {e}")))?;
        if m.format != MAPPING_FORMAT || m.version != MAPPING_VERSION {
            return Err(file_error(
                path,
                format!(
                    "format \"{}\" version {}: expected \"{MAPPING_FORMAT}\" version {MAPPING_VERSION}",
                    m.format, m.version
                ),
            ));
        }
        for c in &m.columns {
            if !JOINT_NAMES.contains(&c.joint.as_str()) {
                return Err(file_error(
                    path,
                    format!(
                        "column {} maps to unknown joint \"{}\" (joints: {})",
                        c.column,
                        c.joint,
                        JOINT_NAMES.join(", ")
                    ),
                ));
            }
            if ![c.sign, c.offset, c.scale].iter().all(|v| v.is_finite()) {
                return Err(file_error(
                    path,
                    format!("column {}: sign, offset and scale must be numbers", c.column),
                ));
            }
        }
        Ok(m)
    }

    pub fn load(path: &Path) -> Result<GloveMapping, ImportError> {
        GloveMapping::parse(&read_text(path)?, path)
    }
}

/// Reads a glove CSV with a mapping, the angles turned into exponential maps along
/// `hand`'s joint axes. `class_column` names an optional label column.
pub fn read(
    path: &Path,
    mapping: &GloveMapping,
    hand: &Hand,
    class_column: Option<&str>,
) -> Result<Demonstrations, ImportError> {
    let text = read_text(path)?;
    let mut reader = csv_reader(&text, true);
    let headers = headers(&mut reader, path)?;
    let find = |name: &str, what: &str| {
        column_index(&headers, name).ok_or_else(|| {
            file_error(
                path,
                format!(
                    "the mapping's {what} column \"{name}\" is not in the file (columns: {})",
                    headers.join(", ")
                ),
            )
        })
    };
    let mapped: Vec<(usize, usize, Axis, f64, f64, f64)> = mapping
        .columns
        .iter()
        .map(|c| {
            let j = JOINT_NAMES
                .iter()
                .position(|n| *n == c.joint)
                .expect("checked when parsed");
            Ok((find(&c.column, "mapped")?, j, c.axis, c.sign, c.offset, c.scale))
        })
        .collect::<Result<_, ImportError>>()?;
    let seq_cols: Vec<usize> = mapping
        .sequence_columns
        .iter()
        .map(|c| find(c, "sequence"))
        .collect::<Result<_, _>>()?;
    let time_col = mapping.time_column.as_deref().map(|c| find(c, "time")).transpose()?;
    let class = class_column
        .map(|c| column_index(&headers, c).ok_or_else(|| file_error(path, format!("no class column \"{c}\""))))
        .transpose()?;

    let mut report = ImportReport::new(path, "glove");
    report.ignored_columns = headers
        .iter()
        .enumerate()
        .filter(|(i, _)| {
            !mapped.iter().any(|m| m.0 == *i) && !seq_cols.contains(i) && Some(*i) != time_col && Some(*i) != class
        })
        .map(|(_, h)| h.clone())
        .collect();
    let mut out = Demonstrations::default();
    let (mut seq, mut last_key, mut last_time): (u32, Option<Vec<String>>, f64) = (0, None, f64::NEG_INFINITY);
    let mut sequences = 0;
    for row in rows(&mut reader, path) {
        let (line, record) = row?;
        report.rows_read += 1;
        if record.len() != headers.len() {
            return Err(line_error(
                path,
                line,
                format!("{} fields, the header has {}", record.len(), headers.len()),
            ));
        }
        let key: Vec<String> = seq_cols.iter().map(|&c| record[c].to_string()).collect();
        let time = time_col.and_then(|c| number(&record[c]));
        let new_seq = last_key.as_ref() != Some(&key) || time.is_some_and(|t| t < last_time);
        if new_seq {
            if last_key.is_some() {
                seq += 1;
            }
            sequences += 1;
        }
        last_key = Some(key);
        last_time = time.unwrap_or(f64::NEG_INFINITY);

        let mut components = [[0f64; 3]; JOINT_COUNT];
        let mut bad = false;
        for &(c, j, axis, sign, offset, scale) in &mapped {
            match number(&record[c]) {
                Some(v) => components[j][axis as usize] += sign * scale * (v - offset),
                None => bad = true,
            }
        }
        if bad {
            report.skip("a mapped value is empty, not a number, or not finite");
            continue;
        }
        let mut posture = [0f32; POSTURE_LEN];
        for (j, [flex, abd, twist]) in components.iter().enumerate() {
            let a = &hand.joints[j].axes;
            let r = a.flexion.as_dvec3() * *flex + a.abduction.as_dvec3() * *abd + a.twist.as_dvec3() * *twist;
            posture[3 * j..3 * j + 3].copy_from_slice(&r.as_vec3().to_array());
        }
        out.postures.push(posture);
        out.sequence.push(seq);
        out.labels
            .push(class.map(|c| record[c].to_string()).unwrap_or_default());
        report.rows_kept += 1;
    }
    report.sequences = sequences;
    let unmapped: Vec<&str> = JOINT_NAMES
        .iter()
        .enumerate()
        .filter(|(j, _)| !mapped.iter().any(|m| m.1 == *j))
        .map(|(_, n)| *n)
        .collect();
    if !unmapped.is_empty() {
        report.notes.push(format!(
            "joints no column measures stay at rest: {}",
            unmapped.join(", ")
        ));
    }
    out.reports.push(report);
    Ok(out)
}
