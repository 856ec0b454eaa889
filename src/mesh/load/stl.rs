//! STL, binary and ASCII. Every facet carries its own corners; `validate` welds them.

use glam::Vec3;

use super::raw::RawMesh;
use crate::mesh::{MeshErrorKind, malformed};

pub(super) fn parse(bytes: &[u8]) -> Result<RawMesh, MeshErrorKind> {
    let declared = (bytes.len() >= 84).then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64);
    let binary_size = declared.map(|n| 84 + 50 * n);
    let looks_ascii = bytes.trim_ascii_start().starts_with(b"solid");
    match binary_size {
        // An exact size match is binary even when the header starts with "solid",
        // as many exporters write it.
        Some(size) if size == bytes.len() as u64 => binary(bytes, declared.unwrap_or(0) as usize),
        _ if looks_ascii => ascii(bytes),
        Some(size) if size > bytes.len() as u64 => Err(malformed(
            "STL",
            format!(
                "the binary header declares {} triangles ({size} bytes) but the file has only {} bytes: truncated",
                declared.unwrap_or(0),
                bytes.len()
            ),
        )),
        Some(_) => {
            let mut raw = binary(bytes, declared.unwrap_or(0) as usize)?;
            raw.warnings
                .push("binary STL has trailing bytes after the last triangle; they were ignored".into());
            Ok(raw)
        }
        None => Err(malformed(
            "STL",
            "too short for binary STL and not ASCII STL (no 'solid')",
        )),
    }
}

fn binary(bytes: &[u8], n: usize) -> Result<RawMesh, MeshErrorKind> {
    let mut raw = RawMesh::default();
    raw.positions.reserve(3 * n);
    raw.triangles.reserve(n);
    for facet in bytes[84..84 + 50 * n].chunks_exact(50) {
        let f = |i: usize| f32::from_le_bytes([facet[i], facet[i + 1], facet[i + 2], facet[i + 3]]);
        let base = raw.positions.len() as u64;
        for corner in 0..3 {
            let o = 12 + 12 * corner;
            raw.positions.push(Vec3::new(f(o), f(o + 4), f(o + 8)));
        }
        raw.triangles.push([base, base + 1, base + 2]);
    }
    Ok(raw)
}

fn ascii(bytes: &[u8]) -> Result<RawMesh, MeshErrorKind> {
    let text = std::str::from_utf8(bytes).map_err(|_| malformed("STL", "ASCII STL that is not valid text"))?;
    let mut raw = RawMesh::default();
    let mut corners: Vec<u64> = Vec::new();
    let mut in_loop = false;
    for (n, line) in text.lines().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.first().copied() {
            Some("vertex") => {
                if !in_loop {
                    return Err(malformed(
                        "STL",
                        format!("line {}: 'vertex' outside 'outer loop'", n + 1),
                    ));
                }
                let coords: Vec<f32> = words[1..]
                    .iter()
                    .map(|w| w.parse::<f32>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| malformed("STL", format!("line {}: a vertex needs three numbers", n + 1)))?;
                if coords.len() != 3 {
                    return Err(malformed(
                        "STL",
                        format!("line {}: a vertex needs three numbers", n + 1),
                    ));
                }
                corners.push(raw.positions.len() as u64);
                raw.positions.push(Vec3::new(coords[0], coords[1], coords[2]));
            }
            Some("outer") => {
                in_loop = true;
                corners.clear();
            }
            Some("endloop") => {
                in_loop = false;
                raw.push_polygon(&corners);
            }
            Some("solid" | "facet" | "endfacet" | "endsolid") | None => {}
            Some(other) => {
                return Err(malformed("STL", format!("line {}: unexpected '{other}'", n + 1)));
            }
        }
    }
    if in_loop {
        return Err(malformed("STL", "the file ends inside a facet: truncated"));
    }
    Ok(raw)
}
