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
        validate(name, src);
    }
}

#[test]
fn unknown_imports_are_errors() {
    assert!(shaders::resolve("x", "#import nothing_here\n").is_err());
    assert!(shaders::source("no_such_shader").is_err());
}

#[test]
fn pod_twins_match_naga_layout() {
    for (module_name, struct_name, size, offsets) in layouts() {
        let src = SHADERS
            .iter()
            .chain(SHARED)
            .find(|(n, _)| *n == module_name)
            .map(|(n, s)| shaders::resolve(n, s).unwrap())
            .unwrap_or_else(|| panic!("no WGSL module {module_name}"));
        let module = validate(module_name, &src);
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
