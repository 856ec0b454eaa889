//! MANO pose CSV, as `../shared/data/ycb_affordance_mano`: a global rotation
//! (`global_0..2`), 15 joints x 3 axis-angle numbers in MANO's joint order
//! (`j0_x .. j14_z`), a translation (`trans_x..z`), and optional other columns (one of
//! them may be the class, e.g. `feix_taxonomy`). Without a header, rows are 51 numbers
//! (global, pose, translation) and an optional last class field.
//!
//! Frames: the rows are poses of MANO's model of one side (the caller says which);
//! their vectors are turned into the hand frame of graspforge's hand of that side by
//! [`crate::hand::mano`] (right: `(a, b, c) -> (-a, c, b)`; left: `(a, b, c) -> (a, -c,
//! b)`). Poses are taken relative to the flat hand
//! (MANO's `flat_hand_mean`); the global rotation and translation place the hand and
//! are not part of a posture: they are read past.

use std::path::Path;

use super::{
    Demonstrations, ImportError, ImportReport, column_index, csv_reader, file_error, headers, line_error, number,
    read_text, rows,
};
use crate::hand::mano::from_mano_frame;
use crate::hand::{POSTURE_LEN, Side};

/// The postures of the MANO rows in `path`, rows of MANO's `side` model, in the
/// frame of graspforge's hand of that side.
pub fn read(path: &Path, class_column: Option<&str>, side: Side) -> Result<Demonstrations, ImportError> {
    let text = read_text(path)?;
    let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    let has_header = first.contains("j0_x");
    let mut reader = csv_reader(&text, has_header);
    let headers = headers(&mut reader, path)?;
    let pose_cols: Vec<usize> = if has_header {
        (0..15)
            .flat_map(|j| ["x", "y", "z"].map(move |a| format!("j{j}_{a}")))
            .map(|n| column_index(&headers, &n).ok_or_else(|| file_error(path, format!("no column {n} in the header"))))
            .collect::<Result<_, _>>()?
    } else {
        (3..3 + POSTURE_LEN).collect()
    };
    let class = match (class_column, has_header) {
        (None, _) => None,
        (Some(c), true) => {
            Some(column_index(&headers, c).ok_or_else(|| file_error(path, format!("no class column \"{c}\"")))?)
        }
        (Some(c), false) => Some(
            c.parse::<usize>()
                .map_err(|_| file_error(path, "without a header the class column is a 0-based number"))?,
        ),
    };
    let mut report = ImportReport::new(path, "mano");
    if has_header {
        report.ignored_columns = headers
            .iter()
            .enumerate()
            .filter(|(i, _)| !pose_cols.contains(i) && Some(*i) != class)
            .map(|(_, h)| h.clone())
            .collect();
    }
    let expected = if has_header {
        headers.len()
    } else {
        51 + class.is_some() as usize
    };
    let mut out = Demonstrations::default();
    for row in rows(&mut reader, path) {
        let (line, record) = row?;
        report.rows_read += 1;
        if record.len() != expected {
            return Err(line_error(
                path,
                line,
                format!("{} fields, expected {expected}", record.len()),
            ));
        }
        let values: Option<Vec<f64>> = pose_cols.iter().map(|&c| number(&record[c])).collect();
        let Some(values) = values else {
            report.skip("a pose value is empty, not a number, or not finite");
            continue;
        };
        super::check_rotations(path, line, &values)?;
        let mut posture = [0f32; POSTURE_LEN];
        for j in 0..15 {
            let v = from_mano_frame(side, [values[3 * j], values[3 * j + 1], values[3 * j + 2]]);
            for k in 0..3 {
                posture[3 * j + k] = v[k] as f32;
            }
        }
        // Each MANO grasp is its own sequence: rows are independent grasps.
        out.sequence.push(out.postures.len() as u32);
        out.postures.push(posture);
        out.labels
            .push(class.map(|c| record[c].to_string()).unwrap_or_default());
        report.rows_kept += 1;
    }
    report.sequences = out.postures.len();
    report
        .notes
        .push("global rotation and translation read past: they place the hand, they are not a posture".into());
    out.reports.push(report);
    Ok(out)
}
