// solids.wgsl — the scene's solids, free surface and body force (src/sim/solids.rs), for
// the shaders that sum over boundary neighbours (iisph.wgsl, color_field.wgsl; prepended
// after common.wgsl and query.wgsl by src/gpu/shader.rs `module_with_solids`).
//
// Boundary particles (Akinci et al. 2012) do not move: they are sorted once by their own
// grid of cells
// (`scene.grid.v` cells of `scene.cell.v` from `scene.origin.v`, x fastest), cell k holding
// [solid_start[k], solid_start[k + 1]). They lend the fluid's sums the mass ψ_b = ρ0 V_b
// and carry their solid's velocity v_b; iisph.wgsl extrapolates p_b from the fluid each
// Jacobi iteration (`solid_pressure`, Adami et al. 2012 Eq. 27). With scene.n = 0 (a periodic box) no pass reads
// them, and every pass does the arithmetic it does without solids.
struct Scene {
    n: u32,             // boundary particles
    free_surface: u32,  // 1: clamp p ≥ 0 and count only p > 0 in Eq. 31
    isolated: f32,      // |a_ii| at or below which a free-surface particle gets p = 0
    smooth_warm: u32,   // 1: the warm start takes the Shepard average of p(t − Δt)
    grid: UniformVecu,    // boundary cells per axis
    origin: UniformVecf,  // lower corner of the boundary grid
    gravity: UniformVecf, // body force per unit mass of this frame
    cell: UniformVecf,    // boundary cell size per axis (≥ the support)
    grad_scale: f32,    // factor of the pressure force and a_ii: 1/M with solids, else 1
    div_tolerance: f32, // DFSPH: the divergence solve stops below this average error
    visc_correction: f32, // β h² of the viscous term's correction (iisph.wgsl `viscous_correction`; 0: none)
    summation: u32,     // 1: the source term's ρ*_i by summation at the drifted positions (iisph.wgsl `source_terms`)
}

@group(0) @binding(20) var<uniform> scene: Scene;
@group(0) @binding(33) var solid_xv: texture_2d<f32>;    // (x_b, v_b), a mirror of pairs (`pair_texel`)
@group(0) @binding(34) var solid_psi: texture_2d<f32>;   // ψ_b = ρ0 V_b
@group(0) @binding(35) var solid_start: texture_2d<u32>; // first boundary particle of each cell, then the block flags

// The cells of x's block to visit: BLOCK_CELLS, or 0 where solid_start's flag says that
// no boundary particle lies in the block (the flags follow the cells + 1 cell starts, one
// per cell; src/sim/solids.rs). Outside the grid on a bounded axis: BLOCK_CELLS.
fn solid_cells(x: vecf) -> u32 {
    let c = veci(floor((x - scene.origin.v) / scene.cell.v));
    let g = veci(scene.grid.v);
    let w = select(c, (c + g) % g, periodic_axes() & (c >= veci(0)));
    if (any(w < veci(0)) || any(w >= g)) {
        return BLOCK_CELLS;
    }
    let cells = cells_of(scene.grid.v);
    return textureLoad(solid_start, texel(cells + 1u + linear_index(vecu(w), scene.grid.v)), 0).x;
}

// [first, end) of the boundary particles in cell k (block_offset(k), x fastest) of the
// block around x's boundary cell; empty outside the grid (wrapped on periodic axes).
fn solid_range(x: vecf, k: u32) -> vec2<u32> {
    let c = veci(floor((x - scene.origin.v) / scene.cell.v)) + block_offset(k);
    let g = veci(scene.grid.v);
    // On a periodic axis x lies in [0, L), so c ≥ −1 and c + g ≥ 0: no remainder of a
    // negative number (which GLSL leaves undefined).
    let w = select(c, (c + g) % g, periodic_axes());
    if (any(w < veci(0)) || any(w >= g)) {
        return vec2<u32>(0u, 0u);
    }
    let cell = linear_index(vecu(w), scene.grid.v);
    return vec2<u32>(textureLoad(solid_start, texel(cell), 0).x, textureLoad(solid_start, texel(cell + 1u), 0).x);
}

// A boundary particle b seen from a fluid particle: x_ib = x_i − x_b (minimum image),
// |x_ib|², and v_b.
struct SolidNeighbor {
    xib: vecf,
    r2: f32,
    vb: vecf,
}

// (x_b, v_b) from the solids' mirror of pairs.
fn solid_xv_of(b: u32) -> Pair {
    return load_pair(solid_xv, b);
}

// x_b alone (one texel in either dimension).
fn solid_x_of(b: u32) -> vecf {
    return load_pair_a(solid_xv, b);
}

// Boundary particle b seen from x_i (the caller tests |x_ib|² < support²).
fn solid_neighbor(xi: vecf, b: u32) -> SolidNeighbor {
    let xv = solid_xv_of(b);
    let xib = min_image(xi - xv.a);
    return SolidNeighbor(xib, dot(xib, xib), xv.b);
}

// Whether a boundary particle lies within the support of x (h2 = support²).
fn solid_within(xi: vecf, h2: f32) -> bool {
    let cells = solid_cells(xi);
    for (var k = 0u; k < cells; k++) {
        let range = solid_range(xi, k);
        for (var b = range.x; b < range.y; b++) {
            if (solid_neighbor(xi, b).r2 < h2) {
                return true;
            }
        }
    }
    return false;
}

fn psi_of(b: u32) -> f32 {
    return textureLoad(solid_psi, texel(b), 0).x;
}

// Σ_b ψ_b W_ib (the boundary part of the density).
fn solid_density(xi: vecf, h2: f32) -> f32 {
    var sum = 0.0;
    let cells = solid_cells(xi);
    for (var k = 0u; k < cells; k++) {
        let range = solid_range(xi, k);
        for (var b = range.x; b < range.y; b++) {
            let nb = solid_neighbor(xi, b);
            if (nb.r2 < h2) {
                sum += psi_of(b) * kernel_w(sqrt(nb.r2));
            }
        }
    }
    return sum;
}

