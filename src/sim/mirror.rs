//! Texture mirrors of the per-particle values that neighbour passes read at a neighbour's
//! index j — (x_j, v_j), ρ_j, v*_j, q_j and a^p_j — and of the neighbour lists (j itself),
//! each in a 2D texture (the lists: a 2D array, one layer per list entry) of
//! `MIRROR_WIDTH` texels per row (particle j at texel (j mod width, j / width); common.wgsl
//! `texel`). The pass that writes a value into its buffer also stores it into its mirror
//! (a write-only storage texture), and the neighbour loops read the mirror with
//! `textureLoad`. The bits are the same: each texel holds the f32 of the buffer. The lists
//! exist only as their texture (written by the density pass, owned by the solver).
//!
//! A mirror of two vectors per particle ((x, v), v*, a^p) has `Dim::pair_texels` texels
//! per particle: one in 2D, two in 3D, in the rows of a group per row of particles
//! (common.wgsl `pair_texel`; the dimension's `pair_lo` … `pair_b` pack and unpack them).
//! q_j with x_j is one texel in either dimension (`scalar_pack`: (q, 0, x) in 2D,
//! (q, x) in 3D).
//!
//! The mirrors of v*_j, q_j and a^p_j also hold x_j (the substep's position, which the
//! neighbour search's reorder fixed): the source, a^p and Jacobi loops then fetch one
//! texel per neighbour beside its list entry, not two.
//!
//! Why textures: on a software rasteriser (lavapipe) a storage-buffer load at a per-lane
//! index becomes a loop over the SIMD lanes, each bounds-checked and inserted one by one,
//! while a texel fetch is one vectorised gather; on a GPU a texture fetch goes through the
//! texture cache and costs no more than the load. docs/performance.md has the measurements.

use crate::dim::Dim;

/// Texels per row of every mirror (`MIRROR_WIDTH` in the shaders, prepended by
/// src/gpu/shader.rs): a power of two, so the texel of j is a mask and a shift.
pub const MIRROR_WIDTH: u32 = 1024;
const _: () = assert!(MIRROR_WIDTH.is_power_of_two());

/// Rows of a mirror of `n` particles, one texel each.
fn mirror_rows(n: u32) -> u32 {
    n.div_ceil(MIRROR_WIDTH).max(1)
}

/// Rows of a mirror of `n` particles, `texels` texels each (common.wgsl `pair_texel`:
/// each row of particles becomes `texels` rows).
pub fn rows_of(n: u32, texels: u32) -> u32 {
    mirror_rows(n) * texels
}

/// The neighbour lists: particle i's count at texel(i) of layer 0 and its entry t at layer
/// t + 1, `nb_row` layers (at least one, unused, where there are no lists).
pub fn neighbour_lists(device: &wgpu::Device, n: u32, nb_row: u32) -> Mirror {
    Mirror::with_layers(device, "mirror neighbour lists", n, Some(nb_row.max(1)), wgpu::TextureFormat::R32Uint)
}

/// One mirror: the texture and its view (bound as a sampled texture where neighbours are
/// read and as a write-only storage texture where the value is written).
pub struct Mirror {
    _texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl Mirror {
    fn new(device: &wgpu::Device, label: &str, n: u32, format: wgpu::TextureFormat) -> Mirror {
        Mirror::with_layers(device, label, n, None, format)
    }

    /// A mirror of two vectors per particle in dimension `dim` (`pair_texel`).
    fn pair(device: &wgpu::Device, label: &str, n: u32, dim: Dim) -> Mirror {
        Mirror::create(device, label, rows_of(n, dim.pair_texels()), None, wgpu::TextureFormat::Rgba32Float)
    }

    /// A 2D texture, or with `layers` a 2D array of that many layers.
    fn with_layers(
        device: &wgpu::Device,
        label: &str,
        n: u32,
        layers: Option<u32>,
        format: wgpu::TextureFormat,
    ) -> Mirror {
        Mirror::create(device, label, mirror_rows(n), layers, format)
    }

    fn create(
        device: &wgpu::Device,
        label: &str,
        rows: u32,
        layers: Option<u32>,
        format: wgpu::TextureFormat,
    ) -> Mirror {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: MIRROR_WIDTH, height: rows, depth_or_array_layers: layers.unwrap_or(1) },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::STORAGE_BINDING,
            view_formats: &[],
        });
        // An array view even of one layer (the shaders' type).
        let dimension = layers.map(|_| wgpu::TextureViewDimension::D2Array);
        let view = texture.create_view(&wgpu::TextureViewDescriptor { dimension, ..Default::default() });
        Mirror { _texture: texture, view }
    }
}

/// The mirrors of one simulation (one of each: a substep writes each before it reads it).
pub struct Mirrors {
    /// (x_j, v_j) of the current set in sorted order, written by the neighbour search's
    /// reorder (shaders/neighbors.wgsl).
    pub xv: Mirror,
    /// ρ_j, written by the density pass.
    pub rho: Mirror,
    /// (v*_j, x_j), written by `predict`.
    pub v_star: Mirror,
    /// (q_j, x_j) (`scalar_pack`), q_j = p_j/ρ_j², written wherever p_j is.
    pub q: Mirror,
    /// (a^p_j, x_j), written by the pressure-acceleration pass.
    pub a_p: Mirror,
}

impl Mirrors {
    /// The mirrors of `n` particles in dimension `dim`: (x, v), v* and a^p as mirrors of
    /// two vectors (`Mirror::pair`: one texel per particle in 2D, two in 3D); q with x_j
    /// fits one texel in either.
    pub fn new(device: &wgpu::Device, n: u32, dim: Dim) -> Mirrors {
        // Rgba32Float for the vectors: OpenGL ES (the GL backend) has no two-component
        // storage images (and v*, q and a^p carry x_j in .zw).
        use wgpu::TextureFormat::{R32Float, Rgba32Float};
        Mirrors {
            xv: Mirror::pair(device, "mirror x, v", n, dim),
            rho: Mirror::new(device, "mirror rho", n, R32Float),
            v_star: Mirror::pair(device, "mirror v*", n, dim),
            q: Mirror::new(device, "mirror q", n, Rgba32Float),
            a_p: Mirror::pair(device, "mirror a_p", n, dim),
        }
    }
}
