//! Grasp records: one JSON object per line (JSON Lines). The fields every record has
//! are documented in docs/records.md; fields this reader does not know are kept, so
//! records written by later stages (metrics, provenance) pass through `eval`.

use std::path::{Path, PathBuf};

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::hand::{Posture, WristPose};

/// The schema version written into records.
pub const SCHEMA_VERSION: u32 = 1;

/// One grasp: a hand, its posture and where its wrist is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspRecord {
    /// `default-right`, `default-left`, or the path of a hand file (relative to the
    /// records file's folder, or to the working directory).
    pub hand: String,
    /// 45 numbers: an exponential map (radians) per joint, MANO joint order. Any
    /// other count is refused when a record is read.
    #[serde(with = "posture_field")]
    pub posture: Posture,
    pub wrist: WristPose,
    /// Every other field, kept as it was.
    #[serde(flatten)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

/// A posture as a JSON array of exactly 45 numbers.
mod posture_field {
    use serde::de::Error;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use crate::hand::{POSTURE_LEN, Posture};

    pub fn serialize<S: Serializer>(p: &Posture, s: S) -> Result<S::Ok, S::Error> {
        p.as_slice().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Posture, D::Error> {
        let v = Vec::<f32>::deserialize(d)?;
        let n = v.len();
        v.try_into().map_err(|_| {
            D::Error::custom(format!(
                "posture has {n} numbers; a posture is {POSTURE_LEN} (15 joints x 3, MANO order)"
            ))
        })
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot read grasp records {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path} line {line}: {message}")]
    Line {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{0} holds no grasp records (one JSON object per line is expected)")]
    Empty(PathBuf),
}

impl GraspRecord {
    pub fn new(hand: &str, posture: &Posture, wrist: WristPose) -> GraspRecord {
        GraspRecord {
            hand: hand.to_string(),
            posture: *posture,
            wrist,
            extra: Default::default(),
        }
    }

    /// The posture.
    pub fn posture(&self) -> Posture {
        self.posture
    }

    /// Parses and checks one line.
    pub fn parse(line: &str) -> Result<GraspRecord, String> {
        let record: GraspRecord = serde_json::from_str(line).map_err(|e| {
            let hint = if line.contains("NaN") || line.contains("Infinity") {
                " (NaN and Infinity are not JSON numbers)"
            } else {
                ""
            };
            format!("not a grasp record: {e}{hint}")
        })?;
        record.check()?;
        Ok(record)
    }

    /// Checks lengths and finiteness.
    pub fn check(&self) -> Result<(), String> {
        if let Some(i) = self.posture.iter().position(|v| !v.is_finite()) {
            return Err(format!("posture number {i} is {}", self.posture[i]));
        }
        let finite = |v: Vec3| v.is_finite();
        if !finite(self.wrist.rotation) || !finite(self.wrist.translation) {
            return Err("the wrist pose has a non-finite number".into());
        }
        if self.hand.trim().is_empty() {
            return Err("the hand is empty".into());
        }
        Ok(())
    }
}

/// Reads a JSON Lines file of grasp records, blank lines skipped, each line checked;
/// the first bad line is the error. Returns `(line number, record)` pairs.
pub fn read_records(path: &Path) -> Result<Vec<(usize, GraspRecord)>, RecordError> {
    let text = std::fs::read_to_string(path).map_err(|source| RecordError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let record = GraspRecord::parse(line).map_err(|message| RecordError::Line {
            path: path.to_path_buf(),
            line: i + 1,
            message,
        })?;
        out.push((i + 1, record));
    }
    if out.is_empty() {
        return Err(RecordError::Empty(path.to_path_buf()));
    }
    Ok(out)
}
