//! Stanford PLY: ASCII and binary (little and big endian), any scalar type for the
//! coordinates, any count and index type for the face lists, polygons triangulated.
//! Elements other than `vertex` and `face` are read past.

use glam::Vec3;

use super::raw::RawMesh;
use crate::mesh::{MeshErrorKind, malformed};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }
    fn is_integer(self) -> bool {
        !matches!(self, Self::F32 | Self::F64)
    }
}

#[derive(Debug)]
enum Property {
    Scalar { name: String, ty: Scalar },
    List { name: String, count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

#[derive(Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

fn bad(detail: impl Into<String>) -> MeshErrorKind {
    malformed("PLY", detail)
}

fn parse_header(text: &str) -> Result<(Encoding, Vec<Element>), MeshErrorKind> {
    let mut lines = text.lines().map(str::trim);
    if lines.next() != Some("ply") {
        return Err(bad("the file does not start with 'ply'"));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    for line in lines {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            [] | ["comment", ..] | ["obj_info", ..] => {}
            ["format", f, _version] => {
                encoding = Some(match *f {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::Little,
                    "binary_big_endian" => Encoding::Big,
                    other => return Err(bad(format!("unknown format '{other}'"))),
                })
            }
            ["element", name, count] => elements.push(Element {
                name: name.to_string(),
                count: count
                    .parse()
                    .map_err(|_| bad(format!("element '{name}' has an invalid count '{count}'")))?,
                properties: Vec::new(),
            }),
            ["property", "list", count, item, name] => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| bad("a property before any element"))?;
                let (Some(count), Some(item)) = (Scalar::parse(count), Scalar::parse(item)) else {
                    return Err(bad(format!("unknown type in list property '{name}'")));
                };
                if !count.is_integer() {
                    return Err(bad(format!("list property '{name}' has a non-integer count type")));
                }
                element.properties.push(Property::List {
                    name: name.to_string(),
                    count,
                    item,
                });
            }
            ["property", ty, name] => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| bad("a property before any element"))?;
                let ty = Scalar::parse(ty).ok_or_else(|| bad(format!("unknown type '{ty}' of property '{name}'")))?;
                element.properties.push(Property::Scalar {
                    name: name.to_string(),
                    ty,
                });
            }
            ["end_header"] => break,
            _ => return Err(bad(format!("unexpected header line '{line}'"))),
        }
    }
    Ok((
        encoding.ok_or_else(|| bad("the header has no 'format' line"))?,
        elements,
    ))
}

/// Reads values one at a time from the body, in whichever encoding.
struct Body<'a> {
    bytes: &'a [u8],
    pos: usize,
    encoding: Encoding,
}

impl Body<'_> {
    /// The next value; `Err(None)` at the end of the data, `Err(Some(word))` for ASCII
    /// text that is not a number.
    fn value(&mut self, ty: Scalar) -> Result<f64, Option<String>> {
        if self.encoding == Encoding::Ascii {
            while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            let start = self.pos;
            while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            let word = String::from_utf8_lossy(&self.bytes[start..self.pos]);
            return if word.is_empty() {
                Err(None)
            } else {
                word.parse().map_err(|_| Some(word.chars().take(40).collect()))
            };
        }
        let n = ty.size();
        let chunk = self.bytes.get(self.pos..self.pos + n).ok_or(None)?;
        self.pos += n;
        let mut b = [0u8; 8];
        b[..n].copy_from_slice(chunk);
        if self.encoding == Encoding::Big {
            b[..n].reverse();
        }
        Ok(match ty {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes(b),
        })
    }

    fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }
}

pub(super) fn parse(bytes: &[u8]) -> Result<RawMesh, MeshErrorKind> {
    if !bytes.starts_with(b"ply") {
        return Err(bad("the file does not start with 'ply'"));
    }
    let header_end = find(bytes, b"end_header")
        .ok_or_else(|| bad("no 'end_header' line (not a PLY file, or a truncated header)"))?;
    let mut body_start = header_end + b"end_header".len();
    // The header ends with one line terminator: \n, or \r\n.
    if bytes.get(body_start) == Some(&b'\r') {
        body_start += 1;
    }
    if bytes.get(body_start) == Some(&b'\n') {
        body_start += 1;
    }
    let header =
        std::str::from_utf8(&bytes[..header_end + b"end_header".len()]).map_err(|_| bad("the header is not text"))?;
    let (encoding, elements) = parse_header(header)?;
    let mut body = Body {
        bytes: &bytes[body_start..],
        pos: 0,
        encoding,
    };

    let mut raw = RawMesh::default();
    let mut saw_vertex = false;
    let mut corners: Vec<u64> = Vec::new();
    for element in &elements {
        let is_vertex = element.name == "vertex";
        let is_face = element.name == "face";
        saw_vertex |= is_vertex;
        let (xyz, face_list) = roles(element)?;
        if is_face && face_list.is_none() {
            return Err(bad("the face element has no vertex index list"));
        }
        // An entry without properties holds nothing: there is nothing to read, but a
        // count beyond the bytes left says the header is not to be trusted.
        if element.properties.is_empty() {
            if element.count > body.remaining() {
                return Err(bad(format!(
                    "element '{}' claims {} entries without properties, more than the {} bytes that follow the header",
                    element.name,
                    element.count,
                    body.remaining()
                )));
            }
            continue;
        }
        // Never trust a count in the header beyond what the body could hold.
        if element.count.saturating_mul(min_entry_size(element, encoding)) > body.remaining().saturating_add(1) {
            return Err(truncated(element, 0));
        }
        // Reserve what the body could hold: a vertex takes at least 6 bytes, a face
        // with three corners at least 8 (ASCII "3 a b c\n"), and 12 and 24 to store.
        if is_vertex {
            raw.positions.reserve(element.count.min(body.remaining() / 6));
        }
        if is_face {
            raw.triangles.reserve(element.count.min(body.remaining() / 8));
        }
        let mut values = [0f64; 3];
        for instance in 0..element.count {
            for (k, property) in element.properties.iter().enumerate() {
                match property {
                    Property::Scalar { ty, .. } => {
                        let v = read(&mut body, *ty, element, instance)?;
                        if let Some(axis) = xyz.and_then(|xyz| xyz.iter().position(|&a| a == k)) {
                            values[axis] = v;
                        }
                    }
                    Property::List { count, item, .. } => {
                        let n = read(&mut body, *count, element, instance)?;
                        if !(n >= 0.0 && n.fract() == 0.0) {
                            return Err(bad(format!(
                                "{} {instance} has an invalid list length {n}",
                                element.name
                            )));
                        }
                        let n = n as usize;
                        if n.saturating_mul(if encoding == Encoding::Ascii { 1 } else { item.size() })
                            > body.remaining()
                        {
                            return Err(truncated(element, instance));
                        }
                        let keep = face_list == Some(k);
                        corners.clear();
                        for _ in 0..n {
                            let v = read(&mut body, *item, element, instance)?;
                            if keep {
                                if !(v >= 0.0 && v.fract() == 0.0) {
                                    return Err(bad(format!("face {instance} has an invalid vertex index {v}")));
                                }
                                corners.push(v as u64);
                            }
                        }
                        if keep {
                            raw.push_polygon(&corners);
                        }
                    }
                }
            }
            if is_vertex {
                raw.positions
                    .push(Vec3::new(values[0] as f32, values[1] as f32, values[2] as f32));
            }
        }
    }
    if !saw_vertex {
        return Err(bad("the header declares no vertex element"));
    }
    Ok(raw)
}

/// The fewest bytes an entry of `element` takes: its scalars and list lengths
/// (binary), or a character and a separator per property (ASCII).
fn min_entry_size(element: &Element, encoding: Encoding) -> usize {
    element
        .properties
        .iter()
        .map(|p| match (encoding, p) {
            (Encoding::Ascii, _) => 2,
            (_, Property::Scalar { ty, .. }) => ty.size(),
            (_, Property::List { count, .. }) => count.size(),
        })
        .sum()
}

/// Which of an element's properties are the vertex position's x, y and z (a vertex
/// element), and which is the face's vertex index list (a face element).
fn roles(element: &Element) -> Result<(Option<[usize; 3]>, Option<usize>), MeshErrorKind> {
    let (is_vertex, is_face) = (element.name == "vertex", element.name == "face");
    let axis = |name: &str| {
        element
            .properties
            .iter()
            .position(|p| matches!(p, Property::Scalar { name: n, .. } if n == name))
    };
    let xyz = if is_vertex {
        match (axis("x"), axis("y"), axis("z")) {
            (Some(x), Some(y), Some(z)) => Some([x, y, z]),
            _ => return Err(bad("the vertex element lacks an x, y or z property")),
        }
    } else {
        None
    };
    let face_list = if is_face {
        element
            .properties
            .iter()
            .position(
                |p| matches!(p, Property::List { name, .. } if name == "vertex_indices" || name == "vertex_index"),
            )
            .or_else(|| {
                element
                    .properties
                    .iter()
                    .position(|p| matches!(p, Property::List { .. }))
            })
    } else {
        None
    };
    Ok((xyz, face_list))
}

fn read(body: &mut Body, ty: Scalar, element: &Element, instance: usize) -> Result<f64, MeshErrorKind> {
    body.value(ty).map_err(|word| match word {
        None => truncated(element, instance),
        Some(word) => bad(format!(
            "'{word}' is not a number (element '{}', entry {instance})",
            element.name
        )),
    })
}

fn truncated(element: &Element, instance: usize) -> MeshErrorKind {
    bad(format!(
        "the file ends early: in element '{}' at entry {instance} of {}",
        element.name, element.count
    ))
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}
