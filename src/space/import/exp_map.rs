//! Exponential-map CSV: 45 numbers per row, one exponential map (radians) per joint in
//! MANO joint order, an optional header, optional class and sequence columns. The rows
//! of a file are one sequence unless a sequence column says otherwise.

use std::path::Path;

use super::{
    Demonstrations, ImportError, ImportReport, check_rotations, column_index, csv_reader, headers, line_error, number,
    read_text, rows,
};
use crate::hand::POSTURE_LEN;

/// Reads an exponential-map CSV. `class_column` and `sequence_column` name columns
/// (or give their 0-based numbers); they are not part of the 45.
pub fn read(
    path: &Path,
    class_column: Option<&str>,
    sequence_column: Option<&str>,
) -> Result<Demonstrations, ImportError> {
    let text = read_text(path)?;
    let first = text
        .lines()
        .find(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .unwrap_or("");
    // A header is a first line with a field that is not a number.
    let has_header = first
        .split(',')
        .any(|f| number(f.trim()).is_none() && !f.trim().is_empty());
    let mut reader = csv_reader(&text, has_header);
    let headers = headers(&mut reader, path)?;
    let named = |name: Option<&str>, what: &str| -> Result<Option<usize>, ImportError> {
        match name {
            None => Ok(None),
            Some(n) => column_index(&headers, n)
                .or_else(|| if has_header { None } else { n.parse().ok() })
                .map(Some)
                .ok_or_else(|| {
                    super::file_error(
                        path,
                        format!("no {what} column \"{n}\" (columns: {})", headers.join(", ")),
                    )
                }),
        }
    };
    let class = named(class_column, "class")?;
    let seq = named(sequence_column, "sequence")?;
    if class.is_some() && class == seq {
        return Err(super::file_error(
            path,
            "the class and the sequence are the same column: name two different ones",
        ));
    }
    let extra = class.is_some() as usize + seq.is_some() as usize;
    let mut out = Demonstrations::default();
    let mut report = ImportReport::new(path, "exp-map");
    let mut seq_ids: Vec<String> = Vec::new();
    for row in rows(&mut reader, path) {
        let (line, record) = row?;
        report.rows_read += 1;
        if record.len() != POSTURE_LEN + extra {
            return Err(line_error(
                path,
                line,
                format!(
                    "{} fields, expected {} ({POSTURE_LEN} exponential-map numbers{})",
                    record.len(),
                    POSTURE_LEN + extra,
                    if extra > 0 {
                        " plus the class/sequence columns"
                    } else {
                        ""
                    }
                ),
            ));
        }
        // A column named by number may lie past this row's fields.
        if let Some(c) = [class, seq].into_iter().flatten().find(|&c| c >= record.len()) {
            return Err(line_error(
                path,
                line,
                format!(
                    "column {c} is named for the class or sequence, but the row has {} fields",
                    record.len()
                ),
            ));
        }
        let values: Option<Vec<f64>> = record
            .iter()
            .enumerate()
            .filter(|&(i, _)| Some(i) != class && Some(i) != seq)
            .map(|(_, f)| number(f))
            .collect();
        let Some(values) = values else {
            report.skip("a value is empty, not a number, or not finite");
            continue;
        };
        check_rotations(path, line, &values)?;
        let posture: [f32; POSTURE_LEN] = std::array::from_fn(|k| values[k] as f32);
        let label = class.map(|c| record[c].to_string()).unwrap_or_default();
        let s = match seq {
            Some(c) => match seq_ids.iter().position(|x| x == &record[c]) {
                Some(i) => i,
                None => {
                    seq_ids.push(record[c].to_string());
                    seq_ids.len() - 1
                }
            },
            None => 0,
        };
        out.postures.push(posture);
        out.sequence.push(s as u32);
        out.labels.push(label);
        report.rows_kept += 1;
    }
    report.sequences = seq_ids.len().max(1);
    out.reports.push(report);
    Ok(out)
}
