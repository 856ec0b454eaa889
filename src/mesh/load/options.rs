//! How a mesh file is read (its unit, an extra scale) and what loading reports.

/// The length unit a mesh file is written in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    Mm,
    Cm,
    #[default]
    M,
    In,
    /// Metres, unless the object read in metres is out of hand scale
    /// ([`HAND_SCALE_M`]): then millimetres or centimetres, whichever reads it
    /// nearest a hand-held object's size ([`Units::for_size`]). Loading says which.
    Auto,
}

/// The sizes of object a hand grasps: its largest side between these (metres). An
/// object outside them is read in the wrong unit, most often (STL and many OBJ files
/// are in millimetres).
pub const HAND_SCALE_M: [f64; 2] = [0.005, 3.0];

/// A human hand's length, wrist to middle fingertip (metres): the default hand's,
/// named beside an object's size in the warning for one out of hand scale.
pub const HAND_LENGTH_M: f64 = 0.19;

/// The size that `--units auto` reads an object nearest to (metres): a hand-held
/// object's (the YCB objects' largest sides are 0.1-0.3 m).
const TYPICAL_OBJECT_M: f64 = 0.15;

impl Units {
    pub const ALL: [Units; 5] = [Units::Mm, Units::Cm, Units::M, Units::In, Units::Auto];

    /// The unit that reads an object whose largest side is `size` file units (times
    /// `scale`) within hand scale and nearest a hand-held object's size: millimetres,
    /// centimetres or metres; `None` when none of them reads it within hand scale.
    ///
    /// ```
    /// use graspforge::mesh::Units;
    /// assert_eq!(Units::for_size(160.0, 1.0), Some(Units::Mm));
    /// assert_eq!(Units::for_size(16.0, 1.0), Some(Units::Cm));
    /// assert_eq!(Units::for_size(0.16, 1.0), Some(Units::M));
    /// assert_eq!(Units::for_size(1e9, 1.0), None);
    /// ```
    pub fn for_size(size: f64, scale: f64) -> Option<Units> {
        let [lo, hi] = HAND_SCALE_M;
        [Units::Mm, Units::Cm, Units::M]
            .into_iter()
            .map(|u| (u, size * scale * u.metres()))
            .filter(|&(_, m)| (lo..=hi).contains(&m))
            .min_by(|a, b| {
                let off = |m: f64| (m / TYPICAL_OBJECT_M).ln().abs();
                off(a.1).total_cmp(&off(b.1))
            })
            .map(|(u, _)| u)
    }

    /// The unit's name as written on the command line and in manifests.
    pub fn name(self) -> &'static str {
        match self {
            Units::Mm => "mm",
            Units::Cm => "cm",
            Units::M => "m",
            Units::In => "in",
            Units::Auto => "auto",
        }
    }

    /// Metres per file unit.
    pub fn metres(self) -> f64 {
        match self {
            Units::Mm => 1e-3,
            Units::Cm => 1e-2,
            Units::M => 1.0,
            Units::In => 0.0254,
            // Until loading has read the object's size.
            Units::Auto => 1.0,
        }
    }

    /// The unit's name in words.
    pub fn word(self) -> &'static str {
        match self {
            Units::Mm => "millimetres",
            Units::Cm => "centimetres",
            Units::M => "metres",
            Units::In => "inches",
            Units::Auto => "the unit its size suggests",
        }
    }
}

/// How to read a mesh: the file's unit and an extra uniform scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadOptions {
    pub units: Units,
    pub scale: f64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            units: Units::M,
            scale: 1.0,
        }
    }
}

impl LoadOptions {
    /// The factor that takes file coordinates to metres.
    pub fn factor(&self) -> f64 {
        self.units.metres() * self.scale
    }
}

/// What loading found besides the mesh itself.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LoadReport {
    pub format: &'static str,
    /// The unit the file was read in: the one asked for, or the one `--units auto`
    /// chose.
    pub units: Units,
    /// Triangles after polygons were triangulated, before degenerate ones were dropped.
    pub input_triangles: usize,
    /// Zero-area triangles (repeated corners or collinear ones) that were dropped.
    pub degenerate_removed: usize,
    /// Vertices at bit-identical positions that were merged (STL and glTF split them per face or seam).
    pub duplicate_vertices_merged: usize,
    /// Things the user should know that did not stop loading (a missing .mtl, suspicious units).
    pub warnings: Vec<String>,
    /// What `--units auto` read the file in, when that was not metres.
    pub units_note: Option<String>,
    pub load_seconds: f64,
}

impl LoadReport {
    /// `--units auto`'s note, then the warnings: everything loading has to say.
    pub fn messages(&self) -> impl Iterator<Item = &String> {
        self.units_note.iter().chain(&self.warnings)
    }
}

impl std::fmt::Display for Units {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Units {
    type Err = String;

    /// `mm`, `cm`, `m`, `in` or `auto`, in any case.
    fn from_str(s: &str) -> Result<Units, String> {
        Units::ALL
            .into_iter()
            .find(|u| u.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| format!("unknown unit '{s}' (expected mm, cm, m, in or auto)"))
    }
}
