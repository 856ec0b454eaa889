//! Each kernel's bindings, in binding order, with the name and access the WGSL
//! declares: the host builds its bind groups from these lists, and tests/shaders.rs
//! checks every list against naga's reading of the shader. A kernel whose shader and
//! host disagree fails a test, not a dispatch.

/// How a binding is accessed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// `var<uniform>`.
    Uniform,
    /// `var<storage, read>`.
    Read,
    /// `var<storage, read_write>`.
    ReadWrite,
}

/// One `@group(0) @binding(i)` variable: its index is its place in the list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Binding {
    pub name: &'static str,
    pub access: Access,
}

const fn uniform(name: &'static str) -> Binding {
    Binding {
        name,
        access: Access::Uniform,
    }
}

const fn read(name: &'static str) -> Binding {
    Binding {
        name,
        access: Access::Read,
    }
}

const fn read_write(name: &'static str) -> Binding {
    Binding {
        name,
        access: Access::ReadWrite,
    }
}

/// A shader (a file stem of `shaders/`) and its group-0 bindings.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    pub shader: &'static str,
    pub bindings: &'static [Binding],
}

pub const KINEMATICS: Layout = Layout {
    shader: "kinematics",
    bindings: &[
        uniform("params"),
        read("hand"),
        read("model"),
        read("candidates"),
        read_write("centres"),
        read_write("posture_terms"),
        read_write("cores"),
    ],
};

pub const SENSORS: Layout = Layout {
    shader: "sensors",
    bindings: &[
        uniform("params"),
        read("nodes"),
        read("corners"),
        read("features"),
        read("winding"),
        read("centres"),
        read_write("readings"),
    ],
};

pub const COLLIDE: Layout = Layout {
    shader: "collide",
    bindings: &[
        uniform("params"),
        read("nodes"),
        read("corners"),
        read("features"),
        read("winding"),
        read("centres"),
        read("readings"),
        read("hand"),
        read("cores"),
        read("candidates"),
        read("records"),
        read_write("collisions"),
    ],
};

pub const SCORE_SENSORS: Layout = Layout {
    shader: "score_sensors",
    bindings: &[
        uniform("params"),
        read("hand"),
        read("centres"),
        read("readings"),
        read("posture_terms"),
        read_write("records"),
    ],
};

pub const SCORE: Layout = Layout {
    shader: "score",
    bindings: &[
        uniform("params"),
        read("hand"),
        read("collisions"),
        read_write("records"),
    ],
};

pub const POINT_TRIANGLE_DISTANCE: Layout = Layout {
    shader: "point_triangle_distance",
    bindings: &[
        uniform("params"),
        read("queries"),
        read("triangles"),
        read_write("distances"),
    ],
};

pub const THUMBNAIL_VERTEX: Layout = Layout {
    shader: "thumbnail_vertex",
    bindings: &[uniform("camera")],
};

pub const THUMBNAIL_SKINNED_VERTEX: Layout = Layout {
    shader: "thumbnail_skinned_vertex",
    bindings: &[uniform("camera"), uniform("joints")],
};

pub const THUMBNAIL_FRAGMENT: Layout = Layout {
    shader: "thumbnail_fragment",
    bindings: &[uniform("camera")],
};

/// Every shader's layout.
pub const ALL: &[Layout] = &[
    KINEMATICS,
    SENSORS,
    COLLIDE,
    SCORE_SENSORS,
    SCORE,
    POINT_TRIANGLE_DISTANCE,
    THUMBNAIL_VERTEX,
    THUMBNAIL_SKINNED_VERTEX,
    THUMBNAIL_FRAGMENT,
];

impl Layout {
    /// Its storage buffers (what `max_storage_buffers_per_shader_stage` limits).
    pub fn storage_buffers(&self) -> u32 {
        self.bindings.iter().filter(|b| b.access != Access::Uniform).count() as u32
    }

    /// Bind-group entries for `buffers`, given by binding name; an error when a name
    /// is missing, extra or out of order.
    pub fn entries<'a>(&self, buffers: &[(&str, &'a wgpu::Buffer)]) -> Result<Vec<wgpu::BindGroupEntry<'a>>, String> {
        let names: Vec<&str> = buffers.iter().map(|(n, _)| *n).collect();
        let expected: Vec<&str> = self.bindings.iter().map(|b| b.name).collect();
        if names != expected {
            return Err(format!(
                "kernel {}: buffers {names:?} do not match its bindings {expected:?}",
                self.shader
            ));
        }
        Ok(buffers
            .iter()
            .enumerate()
            .map(|(i, (_, b))| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect())
    }
}
