//! WGSL loading: every compute module is `shaders/common.wgsl` (parameters, kernel,
//! periodic minimum image, neighbour cells) followed by its own file, so the kernels
//! and the parameter block exist once; the shaders that colour discs also get
//! `shaders/colormap.wgsl`.

/// The shared prelude of every simulation shader.
pub const COMMON: &str = include_str!("../../shaders/common.wgsl");

/// The colour map lookup, prepended to the shaders that colour discs (render.wgsl,
/// color_field.wgsl), which declare its `colormap` uniform.
pub const COLORMAP: &str = include_str!("../../shaders/colormap.wgsl");

/// Compiles `common.wgsl` + `body` into a shader module.
pub fn module_with_common(device: &wgpu::Device, label: &str, body: &str) -> wgpu::ShaderModule {
    let source = format!("{COMMON}\n{body}");
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// Compiles a standalone WGSL source.
pub fn module(device: &wgpu::Device, label: &str, source: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}
