// common.wgsl — prepended to every simulation shader (see src/gpu/shader.rs):
// the parameter block, the 2D cubic-spline kernel (twin of src/kernel.rs), the periodic
// minimum image and the 3×3 cell neighbourhood of the uniform grid.

struct Params {
    n: u32,              // particle count
    n_padded: u32,       // sort length (power of two ≥ n, ≥ 512)
    grid_n: u32,         // cells per box side (cell size = box_size / grid_n ≥ support)
    max_iterations: u32, // Jacobi iteration cap
    box_size: f32,       // L of the periodic box [0, L]²
    cell_size: f32,      // L / grid_n
    h: f32,              // smoothing length
    support: f32,        // support radius 2h
    mass: f32,           // m = ρ0·dx²
    rho0: f32,           // rest density ρ0
    nu: f32,             // kinematic viscosity ν
    dt: f32,             // Δt of one substep
    omega: f32,          // Jacobi relaxation ω (Eq. 28)
    tolerance: f32,      // stop when ρ_avg,err < tolerance (Eq. 31)
    min_iterations: u32, // at least this many Jacobi iterations
    sigma: f32,          // kernel normalisation 10/(7π h²)
    eps_visc: f32,       // 0.01 h² (Morris et al. 1997 regulariser)
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> params: Params;

const WG: u32 = 256u;

// Cubic spline (Monaghan 1992), q = r/h, support 2h.
fn kernel_w(r: f32) -> f32 {
    let q = r / params.h;
    if (q < 1.0) {
        return params.sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    }
    if (q < 2.0) {
        let t = 2.0 - q;
        return params.sigma * 0.25 * t * t * t;
    }
    return 0.0;
}

// dW/dr.
fn kernel_dw(r: f32) -> f32 {
    let q = r / params.h;
    if (q < 1.0) {
        return params.sigma / params.h * (-3.0 * q + 2.25 * q * q);
    }
    if (q < 2.0) {
        let t = 2.0 - q;
        return -params.sigma / params.h * 0.75 * t * t;
    }
    return 0.0;
}

// ∇_i W(x_ij) for x_ij = x_i − x_j at distance r.
fn grad_w(xij: vec2<f32>, r: f32) -> vec2<f32> {
    if (r < 1e-12) {
        return vec2<f32>(0.0);
    }
    return kernel_dw(r) / r * xij;
}

// Periodic minimum image of a difference vector.
fn min_image(d: vec2<f32>) -> vec2<f32> {
    return d - params.box_size * round(d / params.box_size);
}

// Cell coordinates of a position in [0, L)².
fn cell_of(x: vec2<f32>) -> vec2<u32> {
    let c = vec2<i32>(floor(x / params.cell_size));
    let g = i32(params.grid_n);
    return vec2<u32>(clamp(c, vec2<i32>(0), vec2<i32>(g - 1)));
}

fn cell_index(c: vec2<u32>) -> u32 {
    return c.y * params.grid_n + c.x;
}

// The 9 cells around cell c, wrapped periodically (grid_n ≥ 3, so they are distinct).
fn neighbour_cells(c: vec2<u32>) -> array<u32, 9> {
    var cells: array<u32, 9>;
    let g = params.grid_n;
    for (var k = 0u; k < 9u; k++) {
        let cx = (c.x + g + (k % 3u) - 1u) % g;
        let cy = (c.y + g + (k / 3u) - 1u) % g;
        cells[k] = cy * g + cx;
    }
    return cells;
}
