//! The WGSL sources, embedded at compile time. A top-level file of `shaders/` holds
//! one entry point; `#import NAME` pulls in `shaders/shared/NAME.wgsl` (once).

/// Shared modules, by import name.
pub const SHARED: &[(&str, &str)] = &[
    ("bvh", include_str!("../../shaders/shared/bvh.wgsl")),
    ("evaluator", include_str!("../../shaders/shared/evaluator.wgsl")),
    ("geometry", include_str!("../../shaders/shared/geometry.wgsl")),
    ("mesh", include_str!("../../shaders/shared/mesh.wgsl")),
    ("segment", include_str!("../../shaders/shared/segment.wgsl")),
    ("thumbnail", include_str!("../../shaders/shared/thumbnail.wgsl")),
];

/// Entry-point shaders, by file stem.
pub const SHADERS: &[(&str, &str)] = &[
    ("collide", include_str!("../../shaders/collide.wgsl")),
    ("kinematics", include_str!("../../shaders/kinematics.wgsl")),
    (
        "point_triangle_distance",
        include_str!("../../shaders/point_triangle_distance.wgsl"),
    ),
    ("score", include_str!("../../shaders/score.wgsl")),
    ("score_sensors", include_str!("../../shaders/score_sensors.wgsl")),
    ("sensors", include_str!("../../shaders/sensors.wgsl")),
    (
        "thumbnail_fragment",
        include_str!("../../shaders/thumbnail_fragment.wgsl"),
    ),
    (
        "thumbnail_skinned_vertex",
        include_str!("../../shaders/thumbnail_skinned_vertex.wgsl"),
    ),
    ("thumbnail_vertex", include_str!("../../shaders/thumbnail_vertex.wgsl")),
];

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ShaderError {
    #[error("no shader named '{0}'")]
    Unknown(String),
    #[error("shader '{shader}' imports unknown module '{module}'")]
    UnknownImport { shader: String, module: String },
}

/// The full source of shader `name`, imports resolved.
pub fn source(name: &str) -> Result<String, ShaderError> {
    let (_, text) = SHADERS
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| ShaderError::Unknown(name.to_string()))?;
    resolve(name, text)
}

/// Resolves `#import` lines of `text` against the shared modules.
pub fn resolve(name: &str, text: &str) -> Result<String, ShaderError> {
    let mut out = String::new();
    let mut done: Vec<&str> = Vec::new();
    resolve_into(name, text, &mut out, &mut done)?;
    Ok(out)
}

fn resolve_into(name: &str, text: &str, out: &mut String, done: &mut Vec<&'static str>) -> Result<(), ShaderError> {
    for line in text.lines() {
        if let Some(module) = line.trim().strip_prefix("#import ") {
            let module = module.trim();
            let Some(&(key, body)) = SHARED.iter().find(|(k, _)| *k == module) else {
                return Err(ShaderError::UnknownImport {
                    shader: name.to_string(),
                    module: module.to_string(),
                });
            };
            if !done.contains(&key) {
                done.push(key);
                resolve_into(name, body, out, done)?;
            }
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    Ok(())
}

/// Compiles shader `name` on the device.
pub fn module(device: &wgpu::Device, name: &str) -> Result<wgpu::ShaderModule, ShaderError> {
    let src = source(name)?;
    Ok(device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    }))
}

/// Compiles one of graspforge's own evaluator kernels without wgpu's injected loop
/// bounding, which costs the divergent BVH traversal dearly on software rasterizers.
/// The kernels bound every loop themselves (an explicit iteration budget, flagged when
/// reached); index clamping stays on.
pub fn trusted_module(device: &wgpu::Device, name: &str) -> Result<wgpu::ShaderModule, ShaderError> {
    let src = source(name)?;
    let desc = wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    };
    let checks = wgpu::ShaderRuntimeChecks {
        force_loop_bounding: false,
        ..wgpu::ShaderRuntimeChecks::checked()
    };
    // SAFETY: every loop of the evaluator kernels runs under its own iteration budget
    // (shaders/sensors.wgsl), or over a fixed or uniform-bounded count.
    Ok(unsafe { device.create_shader_module_trusted(desc, checks) })
}
