//! Demonstration data in: every importer gives postures (45 numbers, MANO joint order,
//! the hand frame of [`crate::hand`]) grouped into sequences, with an optional class
//! label per row, and reports rows read, rows skipped and why.

pub mod bvh;
pub mod exp_map;
pub mod glove;
pub mod mano;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::hand::Posture;

/// What an importer made of one file.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ImportReport {
    pub file: String,
    pub format: &'static str,
    pub rows_read: usize,
    pub rows_kept: usize,
    pub rows_skipped: usize,
    /// Why rows were skipped, with counts.
    pub skipped_because: BTreeMap<String, usize>,
    /// Input columns that mean nothing to the importer, ignored.
    pub ignored_columns: Vec<String>,
    pub sequences: usize,
    pub notes: Vec<String>,
}

impl ImportReport {
    pub fn new(path: &Path, format: &'static str) -> ImportReport {
        ImportReport {
            file: path.display().to_string(),
            format,
            ..Default::default()
        }
    }

    pub fn skip(&mut self, why: impl Into<String>) {
        self.rows_skipped += 1;
        *self.skipped_because.entry(why.into()).or_default() += 1;
    }
}

/// Postures read from demonstrations.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Demonstrations {
    pub postures: Vec<Posture>,
    /// The sequence (trial) of each posture: consecutive rows of one sequence are
    /// consecutive in time, which the exponential-map continuity pass relies on.
    pub sequence: Vec<u32>,
    /// The class label of each posture ("" when none).
    pub labels: Vec<String>,
    pub reports: Vec<ImportReport>,
    /// Classes the general model is not trained on (they still get their own model):
    /// for the synthetic demonstrations, the hook (see [`crate::space::synthetic`]).
    pub not_general: Vec<String>,
}

impl Demonstrations {
    pub fn len(&self) -> usize {
        self.postures.len()
    }

    pub fn is_empty(&self) -> bool {
        self.postures.is_empty()
    }

    /// Appends another file's demonstrations, keeping their sequences apart.
    pub fn extend(&mut self, other: Demonstrations) {
        let base = self.sequence.iter().max().map_or(0, |m| m + 1);
        self.postures.extend(other.postures);
        self.sequence.extend(other.sequence.into_iter().map(|s| s + base));
        self.labels.extend(other.labels);
        self.reports.extend(other.reports);
    }

    /// The distinct labels, sorted.
    pub fn classes(&self) -> Vec<String> {
        let mut c: Vec<String> = self.labels.iter().filter(|l| !l.is_empty()).cloned().collect();
        c.sort();
        c.dedup();
        c
    }

    /// The demonstrations of one label.
    pub fn of_class(&self, label: &str) -> Demonstrations {
        self.select(|l| l == label)
    }

    /// The postures the general model is trained on: all but those of the classes in
    /// `not_general` (all of them when it is empty).
    pub fn general(&self) -> std::borrow::Cow<'_, Demonstrations> {
        if self.not_general.is_empty() {
            return std::borrow::Cow::Borrowed(self);
        }
        std::borrow::Cow::Owned(self.select(|l| !self.not_general.iter().any(|c| c == l)))
    }

    /// The postures whose label `keep` accepts, in order.
    fn select(&self, keep: impl Fn(&str) -> bool) -> Demonstrations {
        let rows: Vec<usize> = (0..self.len()).filter(|&i| keep(&self.labels[i])).collect();
        Demonstrations {
            postures: rows.iter().map(|&i| self.postures[i]).collect(),
            sequence: rows.iter().map(|&i| self.sequence[i]).collect(),
            labels: rows.iter().map(|&i| self.labels[i].clone()).collect(),
            reports: self.reports.clone(),
            not_general: Vec::new(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path} line {line}: {message}")]
    Line {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{path}: {message}")]
    File { path: PathBuf, message: String },
}

pub(crate) fn file_error(path: &Path, message: impl Into<String>) -> ImportError {
    ImportError::File {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

pub(crate) fn line_error(path: &Path, line: usize, message: impl Into<String>) -> ImportError {
    ImportError::Line {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

pub(crate) fn read_text(path: &Path) -> Result<String, ImportError> {
    std::fs::read_to_string(path).map_err(|source| ImportError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// A CSV reader over text, flexible in the number of fields so that rows of the
/// wrong length are reported by the importer, naming their line.
pub(crate) fn csv_reader(text: &str, has_headers: bool) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .has_headers(has_headers)
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes())
}

/// The header row's fields, or none when the reader was made without one.
pub(crate) fn headers(reader: &mut csv::Reader<&[u8]>, path: &Path) -> Result<Vec<String>, ImportError> {
    if !reader.has_headers() {
        return Ok(Vec::new());
    }
    Ok(reader
        .headers()
        .map_err(|e| line_error(path, 1, e.to_string()))?
        .iter()
        .map(String::from)
        .collect())
}

/// The data rows with their line numbers; a row the CSV parser cannot read is an
/// error naming its line.
pub(crate) fn rows<'a>(
    reader: &'a mut csv::Reader<&[u8]>,
    path: &'a Path,
) -> impl Iterator<Item = Result<(usize, csv::StringRecord), ImportError>> + 'a {
    reader.records().map(move |r| {
        let r = r.map_err(|e| line_error(path, e.position().map_or(0, |p| p.line() as usize), e.to_string()))?;
        Ok((r.position().map_or(0, |p| p.line() as usize), r))
    })
}

/// Parses a CSV field as a number; `None` for empty, "nan" and the like.
pub(crate) fn number(field: &str) -> Option<f64> {
    field.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// The largest rotation a joint of an imported posture may have: a full turn
/// (radians). An exponential map past it is no joint's rotation: a file in degrees,
/// or a value such as `1e308` that is not finite once read as a posture's `f32`.
pub(crate) const MAX_JOINT_ROTATION_RAD: f64 = std::f64::consts::TAU;

/// Refuses a row whose joint rotation is out of range ([`MAX_JOINT_ROTATION_RAD`]),
/// naming its line and joint; `values` are the row's 45 numbers, joint by joint.
pub(crate) fn check_rotations(path: &Path, line: usize, values: &[f64]) -> Result<(), ImportError> {
    for (j, v) in values.chunks_exact(3).enumerate() {
        let angle = v[0].hypot(v[1]).hypot(v[2]);
        let as_f32 = v.iter().all(|&x| (x as f32).is_finite());
        if !(angle <= MAX_JOINT_ROTATION_RAD && as_f32) {
            return Err(line_error(
                path,
                line,
                format!(
                    "joint {j} ({})'s rotation is {angle:.3e} rad, more than a full turn \
                     ({MAX_JOINT_ROTATION_RAD:.3} rad): postures are exponential maps in radians",
                    crate::hand::JOINT_NAMES[j]
                ),
            ));
        }
    }
    Ok(())
}

/// The index of a named column, or of a 0-based column number.
pub(crate) fn column_index(headers: &[String], name: &str) -> Option<usize> {
    headers
        .iter()
        .position(|h| h == name)
        .or_else(|| name.parse::<usize>().ok().filter(|&i| i < headers.len()))
}
