//! Every WGSL file parses and validates with naga, the embedded list matches the files
//! on disk, and every `#[repr(C)]` twin has its WGSL struct's size and offsets.

use std::path::Path;

use graspforge::gpu::shaders::{self, SHADERS, SHARED};
use graspforge::gpu::structs::layouts;

fn validate(name: &str, src: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    module
}

fn wgsl_stems(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension().is_some_and(|x| x == "wgsl")).then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    v.sort();
    v
}

#[test]
fn every_shader_validates_and_is_embedded() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let on_disk = wgsl_stems(&root);
    assert!(!on_disk.is_empty(), "no shaders found in {}", root.display());
    let mut embedded: Vec<String> = SHADERS.iter().map(|(n, _)| n.to_string()).collect();
    embedded.sort();
    assert_eq!(on_disk, embedded, "shaders/ and gpu::shaders::SHADERS differ");
    let mut shared: Vec<String> = SHARED.iter().map(|(n, _)| n.to_string()).collect();
    shared.sort();
    assert_eq!(
        wgsl_stems(&root.join("shared")),
        shared,
        "shaders/shared/ and SHARED differ"
    );
    for name in &on_disk {
        let src = shaders::source(name).unwrap();
        let module = validate(name, &src);
        assert_eq!(module.entry_points.len(), 1, "{name} must hold exactly one entry point");
    }
    for (name, src) in SHARED {
        validate(name, &shaders::resolve(name, src).unwrap());
    }
}

#[test]
fn unknown_imports_are_errors() {
    assert!(shaders::resolve("x", "#import nothing_here\n").is_err());
    assert!(shaders::source("no_such_shader").is_err());
}

#[test]
fn pod_twins_match_naga_layout() {
    for graspforge::gpu::structs::Layout {
        module: module_name,
        name: struct_name,
        size,
        offsets,
    } in layouts()
    {
        let module = resolved(module_name);
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).unwrap();
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(struct_name))
            .unwrap_or_else(|| panic!("{module_name} has no struct {struct_name}"));
        let naga::TypeInner::Struct { members, span } = &ty.inner else {
            panic!("{struct_name} is not a struct");
        };
        assert_eq!(*span as usize, size, "{struct_name}: size");
        assert_eq!(layouter[handle].size as usize, size, "{struct_name}: layouter size");
        let naga_offsets: Vec<usize> = members.iter().map(|m| m.offset as usize).collect();
        assert_eq!(naga_offsets, offsets, "{struct_name}: field offsets");
    }
}

/// The value of a WGSL `const` as naga evaluates it.
fn constant(module: &naga::Module, name: &str) -> Option<f64> {
    let (_, c) = module.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name))?;
    match module.global_expressions[c.init] {
        naga::Expression::Literal(l) => Some(match l {
            naga::Literal::U32(v) => v as f64,
            naga::Literal::I32(v) => v as f64,
            naga::Literal::F32(v) => v as f64,
            naga::Literal::F64(v) => v,
            naga::Literal::AbstractInt(v) => v as f64,
            naga::Literal::AbstractFloat(v) => v,
            other => panic!("{name}: unexpected literal {other:?}"),
        }),
        ref e => panic!("{name}: not evaluated to a literal: {e:?}"),
    }
}

fn resolved(module_name: &str) -> naga::Module {
    let src = SHADERS
        .iter()
        .chain(SHARED)
        .find(|(n, _)| *n == module_name)
        .map(|(n, s)| shaders::resolve(n, s).unwrap())
        .unwrap_or_else(|| panic!("no WGSL module {module_name}"));
    validate(module_name, &src)
}

/// Every constant WGSL and Rust share has one value: the shader's const, as naga
/// evaluates it, equals the Rust constant it twins.
#[test]
fn shared_constants_match() {
    let list = graspforge::gpu::structs::constants();
    assert!(list.len() >= 10);
    for (module_name, name, value) in list {
        let module = resolved(module_name);
        let got = constant(&module, name).unwrap_or_else(|| panic!("{module_name} has no const {name}"));
        let tol = if value.fract() == 0.0 { 0.0 } else { 1e-6 * value.abs() };
        assert!(
            (got - value).abs() <= tol,
            "{module_name}::{name}: WGSL {got} against Rust {value}"
        );
    }
}

/// Each shader's group-0 bindings are exactly the host's list, in order: name, index
/// and access. A shader with a binding of its own not in the list fails too.
#[test]
fn kernel_bindings_match_the_host() {
    use graspforge::gpu::bindings::{ALL, Access};
    let mut covered: Vec<&str> = Vec::new();
    for layout in ALL {
        let module = resolved(layout.shader);
        let mut found: Vec<(u32, String, Access)> = module
            .global_variables
            .iter()
            .filter_map(|(_, v)| {
                let b = v.binding.as_ref()?;
                assert_eq!(b.group, 0, "{}: only group 0 is used", layout.shader);
                let access = match v.space {
                    naga::AddressSpace::Uniform => Access::Uniform,
                    naga::AddressSpace::Storage { access } if access.contains(naga::StorageAccess::STORE) => {
                        Access::ReadWrite
                    }
                    naga::AddressSpace::Storage { .. } => Access::Read,
                    ref other => panic!("{}: binding in {other:?}", layout.shader),
                };
                Some((b.binding, v.name.clone().unwrap_or_default(), access))
            })
            .collect();
        found.sort_by_key(|f| f.0);
        let expected: Vec<(u32, String, Access)> = layout
            .bindings
            .iter()
            .enumerate()
            .map(|(i, b)| (i as u32, b.name.to_string(), b.access))
            .collect();
        assert_eq!(found, expected, "{}: WGSL bindings against the host's", layout.shader);
        covered.push(layout.shader);
    }
    // Every entry-point shader with bindings has a host layout.
    for (name, _) in SHADERS {
        let module = resolved(name);
        if module.global_variables.iter().any(|(_, v)| v.binding.is_some()) {
            assert!(covered.contains(name), "{name} has bindings but no host layout");
        }
    }
}
