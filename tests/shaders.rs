//! Every WGSL file in shaders/ compiles and validates on the test adapter (simulation
//! shaders with the common.wgsl prelude, as the program loads them), and every compute
//! entry point builds a pipeline.
mod common;

use iisph::gpu::shader::{module, module_with_common};

/// (file, source, needs the common prelude)
const SHADERS: &[(&str, &str, bool)] = &[
    ("iisph.wgsl", include_str!("../shaders/iisph.wgsl"), true),
    ("neighbors.wgsl", include_str!("../shaders/neighbors.wgsl"), true),
    ("sort.wgsl", include_str!("../shaders/sort.wgsl"), true),
    ("radix.wgsl", include_str!("../shaders/radix.wgsl"), true),
    ("health.wgsl", include_str!("../shaders/health.wgsl"), true),
    ("neighbor_query.wgsl", include_str!("../shaders/neighbor_query.wgsl"), true),
    ("color_field.wgsl", include_str!("../shaders/color_field.wgsl"), true),
    ("render.wgsl", include_str!("../shaders/render.wgsl"), false),
];

#[test]
fn every_shader_module_compiles_and_every_compute_entry_point_builds() {
    let gpu = common::gpu();
    let listed: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".wgsl") && n != "common.wgsl")
        .collect();
    for name in &listed {
        assert!(SHADERS.iter().any(|(n, _, _)| n == name), "shaders/{name} is not covered by this test");
    }
    for (name, source, prelude) in SHADERS {
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let m =
            if *prelude { module_with_common(&gpu.device, name, source) } else { module(&gpu.device, name, source) };
        // Every `@compute` entry point of the file.
        let entries: Vec<&str> = source
            .split("@compute")
            .skip(1)
            .filter_map(|rest| rest.split("fn ").nth(1))
            .filter_map(|rest| rest.split('(').next())
            .map(str::trim)
            .collect();
        for entry in &entries {
            iisph::gpu::util::compute_pipeline(&gpu.device, &m, entry);
        }
        let error = pollster::block_on(scope.pop());
        assert!(error.is_none(), "{name}: {error:?}");
        eprintln!("{name}: {} compute entry points", entries.len());
    }
}
