//! WGSL loading: every compute module is `shaders/common.wgsl` (parameters, kernel,
//! periodic minimum image, neighbour cells) followed by its own file, so the kernels
//! and the parameter block exist once; the shaders that colour discs also get
//! `shaders/colormap.wgsl`.

/// The shared prelude of every simulation shader.
pub const COMMON: &str = include_str!("../../shaders/common.wgsl");

/// The colour map lookup, prepended to the shaders that colour discs (render.wgsl,
/// color_field.wgsl), which declare its `colormap` uniform.
pub const COLORMAP: &str = include_str!("../../shaders/colormap.wgsl");

/// Invocations of the one-workgroup reductions over all particles (`SWG` in the shaders):
/// 8 on a CPU adapter, one SIMD slice of lavapipe, which runs a larger workgroup with
/// barriers as one fibre per slice (with 256 these passes cost ≈ 0.45 ms more per substep
/// at 6000 particles); 256 on a GPU, whose lone workgroup would otherwise make 32 times
/// the sequential loads. The sums' order follows it, so it is part of what an adapter's
/// results depend on.
pub fn reduction_workgroup(device: &wgpu::Device) -> u32 {
    if device.adapter_info().device_type == wgpu::DeviceType::Cpu {
        8
    } else {
        256
    }
}

/// Compiles `common.wgsl` + `body` into a shader module.
pub fn module_with_common(device: &wgpu::Device, label: &str, body: &str) -> wgpu::ShaderModule {
    let swg = reduction_workgroup(device);
    let source = format!("const SWG: u32 = {swg}u;\n{COMMON}\n{body}");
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
