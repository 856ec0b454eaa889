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
}

impl Units {
    pub const ALL: [Units; 4] = [Units::Mm, Units::Cm, Units::M, Units::In];

    /// The unit's name as written on the command line and in manifests.
    pub fn name(self) -> &'static str {
        match self {
            Units::Mm => "mm",
            Units::Cm => "cm",
            Units::M => "m",
            Units::In => "in",
        }
    }

    /// Metres per file unit.
    pub fn metres(self) -> f64 {
        match self {
            Units::Mm => 1e-3,
            Units::Cm => 1e-2,
            Units::M => 1.0,
            Units::In => 0.0254,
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
    /// Triangles after polygons were triangulated, before degenerate ones were dropped.
    pub input_triangles: usize,
    /// Zero-area triangles (repeated corners or collinear ones) that were dropped.
    pub degenerate_removed: usize,
    /// Vertices at bit-identical positions that were merged (STL and glTF split them per face or seam).
    pub duplicate_vertices_merged: usize,
    /// Things the user should know that did not stop loading (a missing .mtl, suspicious units).
    pub warnings: Vec<String>,
    pub load_seconds: f64,
}

impl std::fmt::Display for Units {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Units {
    type Err = String;

    /// `mm`, `cm`, `m` or `in`, in any case.
    fn from_str(s: &str) -> Result<Units, String> {
        Units::ALL
            .into_iter()
            .find(|u| u.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| format!("unknown unit '{s}' (expected mm, cm, m or in)"))
    }
}
