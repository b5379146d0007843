// iisph.wgsl — one IISPH substep (paper §5–6, Algorithm 1) on particles already sorted by
// cell (after dim2.wgsl, common.wgsl and query.wgsl). Neighbours of i: every j in the
// block of cells around x_i's (3×3 in 2D) with periodic minimum-image distance r < support; x_ij = x_i − x_j, ∇W_ij = ∇_i W(x_ij).

struct SolverState {
    iterations: u32, // Jacobi iterations done in this substep
    converged: u32,  // 1 once the stop criterion held
    avg_err: f32,    // ρ_avg,err of the last iteration (Eq. 31)
    slot: u32,       // this substep's row in `stats`
    next_slot: u32,  // reset to 0 by the host before each frame
    s_mean: f32,     // box mean of s_i (periodic compatibility, see `center_source`)
    s_err: f32,      // the relative bound's scale: mean |s_i − s̄|/ρ0 (`source_scale`)
    phase: u32,      // 1 while DFSPH's divergence loop runs (dfsph.wgsl), else 0
}

struct Stat {
    iterations: u32,
    avg_err: f32,  // ρ_avg,err of the last iteration (Eq. 31)
    s_mean: f32,   // box mean of s_i
    max_err: f32,  // max_i |ρ_err,i| of the last iteration (Eq. 30)
    div_iterations: u32, // DFSPH: iterations of the divergence loop (0 otherwise)
    div_err: f32,        // DFSPH: its average error at exit
}

@group(0) @binding(1) var<storage, read_write> pos: array<vecf>;
@group(0) @binding(2) var<storage, read_write> vel: array<vecf>;
@group(0) @binding(3) var<storage, read_write> cell_range: array<vec2<u32>>;
@group(0) @binding(4) var<storage, read_write> rho: array<f32>;
@group(0) @binding(5) var<storage, read_write> v_star: array<vecf>;
// (s_i, a_ii, ρ_i², 0) of particle i: what the Jacobi update reads of it, in one load.
@group(0) @binding(6) var<storage, read_write> sd: array<vec4<f32>>;
// q_i = p_i/ρ_i², written with every p_i of the solve: the a^p pass reads one value of
// each neighbour instead of p_j and ρ_j (on lavapipe a load at a per-lane index costs far
// more than the division it replaces).
@group(0) @binding(7) var<storage, read_write> q: array<f32>;
@group(0) @binding(8) var<storage, read_write> p: array<f32>;
@group(0) @binding(9) var<storage, read_write> a_p: array<vecf>;
// ((Ap)_i − s_i)/ρ0 of the last Jacobi iteration, whose |·| is |ρ_err,i| (Eq. 30), summed
// by `finalize` for Eq. 31 and the relative bound. The particle passes have no workgroup
// reduction (no barrier): lavapipe runs a shader with a barrier as one fibre per 8 lanes
// for the whole shader.
@group(0) @binding(10) var<storage, read_write> residual: array<f32>;
@group(0) @binding(11) var<storage, read_write> state: SolverState;
// [fluid workgroups, 1, 1, 0, boundary workgroups, 1, 1, 0] of the loop's passes.
@group(0) @binding(12) var<storage, read_write> indirect: array<u32, 8>;
// Indirect arguments of iteration l's `finalize` (16-byte entries): zero workgroups until
// iteration l's a^p pass runs and arms it, so once the loop has converged the remaining
// finalize dispatches are empty like the loop's passes (a dispatch cannot clear its own
// indirect arguments, hence one entry per iteration).
@group(0) @binding(21) var<storage, read_write> fin_indirect: array<vec4<u32>>;
@group(0) @binding(13) var<storage, read_write> stats: array<Stat>;
// A particle's shift (δr_i, δv_i) (`shift_particles`).
struct Shift {
    dr: vecf,
    dv: vecf,
}

@group(0) @binding(14) var<storage, read_write> shift: array<Shift>;
@group(0) @binding(15) var<uniform> remedy: Remedy;

// Particle shifting (Lind et al. 2012 with Skillen et al. 2013's D = A h U Δt and
// Monaghan's anti-clump weight 1 + R (W_ij/W(Δx))^n, as in Sun et al. 2017).
struct Remedy {
    a: f32,     // A, the shifting coefficient
    w_dx: f32,  // W(Δx), the kernel at the lattice spacing
    r: f32,     // R = 0.2
    n: f32,     // n = 4
    u: f32,     // U, the velocity scale of D
    n_side: u32, // lattice side n (remeshing)
    dx: f32,     // lattice spacing (remeshing)
    _pad0: f32,
}

@group(0) @binding(16) var<storage, read_write> remesh_pos: array<vecf>;
@group(0) @binding(17) var<storage, read_write> remesh_vel: array<vecf>;
@group(0) @binding(18) var<storage, read_write> remesh_id: array<u32>;
@group(0) @binding(19) var<storage, read_write> remesh_p: array<f32>;

// Texture mirrors of what the neighbour loops read at a neighbour's index j (src/sim/
// mirror.rs): the pass that writes a value into its buffer stores it into its mirror too,
// and the loops fetch it with textureLoad (on lavapipe one vectorised gather instead of a
// bounds-checked load per SIMD lane). Each texel holds the buffer's f32: the same bits.
@group(0) @binding(22) var xv_tex: texture_2d<f32>;  // (x_j, v_j) of the sorted set (the search's reorder)
@group(0) @binding(23) var rho_tex: texture_2d<f32>; // ρ_j (density)
// The three mirrors a pass reads beside the lists hold x_j as well (the position of the
// substep, which holds from the search's reorder to `integrate`), so that those passes
// fetch one record per neighbour beside its list entry instead of two. (x, v), v* and a^p
// are mirrors of pairs (`pair_texel`: one texel per particle in 2D, two in 3D); q with
// x_j is one texel in either dimension (`scalar_pack`).
@group(0) @binding(24) var vs_tex: texture_2d<f32>;  // (v*_j, x_j) (predict)
@group(0) @binding(25) var q_tex: texture_2d<f32>;   // (q_j, x_j) (predict, update_pressure)
@group(0) @binding(26) var ap_tex: texture_2d<f32>;  // (a^p_j, x_j) (pressure_accel)
@group(0) @binding(27) var rho_out: texture_storage_2d<r32float, write>;
@group(0) @binding(28) var vs_out: texture_storage_2d<rgba32float, write>;
@group(0) @binding(29) var q_out: texture_storage_2d<rgba32float, write>;
@group(0) @binding(30) var ap_out: texture_storage_2d<rgba32float, write>;
// The neighbour lists (written by density, read by the passes after it): at texel(i),
// layer 0 holds particle i's count (or NB_END) and layers 1 … count its neighbours.
@group(0) @binding(31) var nbr_tex: texture_2d_array<u32>;
@group(0) @binding(32) var nbr_out: texture_storage_2d_array<r32uint, write>;

// The solids' boundary pressures and surfaces (solids.wgsl has the rest).
@group(0) @binding(36) var solid_p: texture_2d<f32>;     // p_b of the current iterate
@group(0) @binding(37) var solid_p_out: texture_storage_2d<r32float, write>;
// (n_b, (d_b, d_min)): the outward normal of b's solid surface, and b's depth below it and
// the least fluid distance above it that the no-slip term counts (a mirror of pairs).
@group(0) @binding(38) var solid_n: texture_2d<f32>;

fn solid_n_of(b: u32) -> Pair {
    return load_pair(solid_n, b);
}

// No-slip viscosity of the solids, the fluid term with m_b = ψ_b, ρ_b = ρ_i and the
// velocity relative to the wall continued linearly through its surface (Morris et al.
// 1997 Eq. 29–30): Σ_b ψ_b (2ν/ρ_i) (x_ib·∇W_ib)/(|x_ib|² + 0.01h²) β_ib (v_i − v_b),
// β_ib = 1 + d_b / max(n_b·x_ib − d_b, d_min) (the reference's `viscous_acceleration`).
fn solid_viscosity(xi: vecf, vi: vecf, rhoi: f32, h2: f32) -> vecf {
    var a = vecf(0.0);
    let cells = solid_cells(xi);
    for (var k = 0u; k < cells; k++) {
        let range = solid_range(xi, k);
        for (var b = range.x; b < range.y; b++) {
            let nb = solid_neighbor(xi, b);
            if (nb.r2 < h2) {
                let gw = grad_w(nb.xib, sqrt(nb.r2));
                let nd = solid_n_of(b);
                let beta = 1.0 + nd.b.x / max(dot(nd.a, nb.xib) - nd.b.x, nd.b.y);
                a += psi_of(b) * 2.0 * params.nu / rhoi * dot(nb.xib, gw) / (nb.r2 + params.eps_visc) * beta
                    * (vi - nb.vb);
            }
        }
    }
    return a;
}

// (Σ_b ψ_b (v*_i − v_b)·∇W_ib, D^b_i = Σ_b ψ_b ∇W_ib, and where `scene.summation` is set
// Σ_b ψ_b [W(x_ib + δ) − W_ib − δ·∇W_ib], δ = Δt (v*_i − v_b)): the solids' part of the
// source term (the wall's velocity drives the flow) and of the diagonal.
fn solid_source(xi: vecf, vsi: vecf, h2: f32) -> SolidSource {
    var div = 0.0;
    var d = vecf(0.0);
    var beyond = 0.0;
    let cells = solid_cells(xi);
    for (var k = 0u; k < cells; k++) {
        let range = solid_range(xi, k);
        for (var b = range.x; b < range.y; b++) {
            let nb = solid_neighbor(xi, b);
            if (nb.r2 < h2) {
                let r = sqrt(nb.r2);
                let psi = psi_of(b);
                let g = grad_w(nb.xib, r);
                let gw = psi * g;
                let vib = vsi - nb.vb;
                div += dot(vib, gw);
                d += gw;
                if (scene.summation != 0u) {
                    beyond += psi * beyond_first_order(nb.xib, r, params.dt * vib, g);
                }
            }
        }
    }
    return SolidSource(div, d, beyond);
}

struct SolidSource {
    div: f32,    // Σ_b ψ_b (v*_i − v_b)·∇W_ib
    d: vecf,     // D^b_i
    beyond: f32, // Σ_b ψ_b [W(x_ib + δ) − W_ib − δ·∇W_ib]
}

// W(x + δ) − W(x) − δ·∇W(x) at |x| = r, ∇W(x) = gw: the kernel's change over the drift δ
// beyond first order (the summation prediction's remainder over the linear one).
fn beyond_first_order(x: vecf, r: f32, delta: vecf, gw: vecf) -> f32 {
    return kernel_w(length(x + delta)) - kernel_w(r) - dot(delta, gw);
}

// −Σ_b ψ_b (q_i + p_b/ρ0²) ∇W_ib: the solids' pressure force (Eq. 24 with j = b, ρ_b = ρ0).
fn solid_pressure_accel(xi: vecf, qi: f32, h2: f32) -> vecf {
    var a = vecf(0.0);
    let inv_rho0_2 = 1.0 / (params.rho0 * params.rho0);
    let cells = solid_cells(xi);
    for (var k = 0u; k < cells; k++) {
        let range = solid_range(xi, k);
        for (var b = range.x; b < range.y; b++) {
            let nb = solid_neighbor(xi, b);
            if (nb.r2 < h2) {
                let pb = textureLoad(solid_p, texel(b), 0).x;
                a -= psi_of(b) * (qi + pb * inv_rho0_2) * grad_w(nb.xib, sqrt(nb.r2));
            }
        }
    }
    return a;
}

// Σ_b ψ_b a^p_i·∇W_ib: the solids' part of (Ap)_i (Eq. 26; pressure does not move them).
fn solid_laplacian(xi: vecf, api: vecf, h2: f32) -> f32 {
    var sum = 0.0;
    let cells = solid_cells(xi);
    for (var k = 0u; k < cells; k++) {
        let range = solid_range(xi, k);
        for (var b = range.x; b < range.y; b++) {
            let nb = solid_neighbor(xi, b);
            if (nb.r2 < h2) {
                sum += psi_of(b) * dot(api, grad_w(nb.xib, sqrt(nb.r2)));
            }
        }
    }
    return sum;
}

// Boundary pressures of the current iterate (Adami et al. 2012 Eq. 27, the walls at rest
// or in uniform motion: a_b = 0; in DFSPH's divergence loop without the body force, whose
// pressure that solve does not hold):
// p_b = [Σ_f p_f W_bf + Σ_f ρ_f g·(x_b − x_f) W_bf] / Σ_f W_bf over the fluid
// neighbours f of b, 0 without any, clamped at 0 with a free surface (a wall above the
// surface would otherwise pull the fluid onto it). Indirect: empty once converged.
@compute @workgroup_size(WG)
fn solid_pressure(@builtin(global_invocation_id) gid: vec3<u32>) {
    let b = gid.x;
    if (b >= scene.n) {
        return;
    }
    let xb = solid_x_of(b);
    let h2 = params.support * params.support;
    var w_sum = 0.0;
    var p_sum = 0.0;
    let g = select(scene.gravity.v, vecf(0.0), state.phase == 1u);
    var nb = cells_around(xb);
    for (var f = next_in_cells(&nb); f != NB_END; f = next_in_cells(&nb)) {
        let xbf = min_image(xb - x_of(f));
        let r2 = dot(xbf, xbf);
        if (r2 < h2) {
            let w = kernel_w(sqrt(r2));
            let rhof = textureLoad(rho_tex, texel(f), 0).x;
            w_sum += w;
            p_sum += (p[f] + rhof * dot(g, xbf)) * w;
        }
    }
    var pb = select(0.0, p_sum / w_sum, w_sum > 0.0);
    if (scene.free_surface != 0u) {
        pb = max(pb, 0.0);
    }
    textureStore(solid_p_out, texel(b), vec4<f32>(pb, 0.0, 0.0, 0.0));
}

// Entry k of particle i's list (k in list_of(i)).
fn nbr_at(i: u32, k: u32) -> u32 {
    return textureLoad(nbr_tex, texel(i), k, 0).x;
}

// (x_j, v_j) from its mirror.
fn xv_of(j: u32) -> Pair {
    return load_pair(xv_tex, j);
}

// x_j alone (one texel in either dimension).
fn x_of(j: u32) -> vecf {
    return load_pair_a(xv_tex, j);
}

// (v*_j, x_j) from its mirror.
fn vs_of(j: u32) -> Pair {
    return load_pair(vs_tex, j);
}

// (a^p_j, x_j) from its mirror.
fn ap_of(j: u32) -> Pair {
    return load_pair(ap_tex, j);
}

// Stores (v*_i, x_i) into its mirror.
fn store_vs(i: u32, vsi: vecf, xi: vecf) {
    textureStore(vs_out, pair_texel(i, 0u), pair_lo(vsi, xi));
    if (PAIR_TEXELS > 1u) {
        textureStore(vs_out, pair_texel(i, 1u), pair_hi(vsi, xi));
    }
}

// Stores (a_i, x_i) into the a^p mirror.
fn store_ap(i: u32, ai: vecf, xi: vecf) {
    textureStore(ap_out, pair_texel(i, 0u), pair_lo(ai, xi));
    if (PAIR_TEXELS > 1u) {
        textureStore(ap_out, pair_texel(i, 1u), pair_hi(ai, xi));
    }
}

// Neighbour lists: layer 0 of nbr_tex at texel(i) holds the count of the j with
// r_ij < support, layers 1 … count those j in cell order (params.nb_row layers), written
// by `density` at the substep's positions (which hold until `integrate`). A count of
// NB_END (a list too short, or params.nb_row = 0: no lists) makes the passes walk the
// block of cells instead. Either way a pass visits the same j in the same order, so the sums
// are the same.
//
// Each pass adds its summand in a function (`add_…`) and has two loops, over the list
// or over the cells (one iterator serving both would take every lane of a software
// rasteriser through both modes' code, masked).
const NB_END: u32 = 0xffffffffu;

// The entries [x, y) of particle i's list (layers of nbr_tex), or y = NB_END: walk the cells.
fn list_of(i: u32) -> vec2<u32> {
    if (params.nb_row > 0u) {
        let count = textureLoad(nbr_tex, texel(i), 0, 0).x;
        if (count != NB_END) {
            return vec2<u32>(1u, 1u + count);
        }
    }
    return vec2<u32>(0u, NB_END);
}

// The candidates of the query around x_i (query.wgsl; the caller tests r_ij < support).
struct Cells {
    c: vecu,       // x_i's cell
    r: u32,        // current run
    run: Run,
    slots: array<u32, BLOCK_CELLS>,
}

fn cells_around(xi: vecf) -> Cells {
    var it: Cells;
    it.c = cell_of(xi);
    it.slots = query_slots(it.c);
    it.r = 0u;
    it.run = query_run(it.c, it.slots, 0u);
    return it;
}

// The next candidate j, or NB_END.
fn next_in_cells(it: ptr<function, Cells>) -> u32 {
    while ((*it).run.left == 0u) {
        (*it).r += 1u;
        if ((*it).r >= query_runs()) {
            return NB_END;
        }
        (*it).run = query_run((*it).c, (*it).slots, (*it).r);
    }
    let j = (*it).run.j;
    // Through a local: naga 30's SPIR-V writer fails on `&(*it).run` as an argument.
    var run = (*it).run;
    run_next(&run);
    (*it).run = run;
    return j;
}

var<workgroup> wg_sum: array<f32, SWG>;
var<workgroup> wg_max: array<f32, SWG>;
var<workgroup> wg_first: u32;

fn workgroups_for_particles() -> u32 {
    return (params.n + WG - 1u) / WG;
}

// Density by summation: ρ_i = Σ_j m_j W_ij (j = i included).
@compute @workgroup_size(WG)
fn density(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let xi = pos[i];
    let c = cell_of(xi);
    let slots = query_slots(c);
    let h2 = params.support * params.support;
    var sum = 0.0;
    var p_sum = 0.0;
    var count = 0u;
    let smoothed = scene.smooth_warm != 0u;
    for (var r = 0u; r < query_runs(); r++) {
        var run = query_run(c, slots, r);
        while (run.left > 0u) {
            let j = run.j;
            let xij = run_image(run, xi - x_of(j));
            let r2 = dot(xij, xij);
            if (r2 < h2) {
                let w = kernel_w(sqrt(r2));
                sum += w;
                if (smoothed) {
                    p_sum += p[j] * w;
                }
                if (count + 1u < params.nb_row) {
                    textureStore(nbr_out, texel(i), count + 1u, vec4<u32>(j, 0u, 0u, 0u));
                }
                count += 1u;
            }
            run_next(&run);
        }
    }
    if (smoothed) {
        // The Shepard average p̄_i = Σ_j p_j W_ij / Σ_j W_ij of the last substep's
        // pressure, which `predict` takes in place of p_i for the warm start (q_i holds it
        // until then: `predict` reads q_i before it writes it).
        q[i] = p_sum / sum;
    }
    var rhoi = params.mass * sum;
    if (scene.n > 0u) {
        rhoi += solid_density(xi, h2);
    }
    rho[i] = rhoi;
    textureStore(rho_out, texel(i), vec4<f32>(rhoi, 0.0, 0.0, 0.0));
    if (params.nb_row > 0u) {
        let listed = select(NB_END, count, count + 1u <= params.nb_row);
        textureStore(nbr_out, texel(i), 0u, vec4<u32>(listed, 0u, 0u, 0u));
    }
}

// Non-pressure acceleration (Morris et al. 1997 laminar viscosity, μ = ρν):
// a_i = Σ_j m_j (μ_i+μ_j)/(ρ_i ρ_j) (x_ij·∇W_ij)/(|x_ij|² + 0.01h²) v_ij; v* = v + Δt a (Eq. 23).
@compute @workgroup_size(WG)
fn predict(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let xi = pos[i];
    let vi = vel[i];
    let rhoi = rho[i];
    let h2 = params.support * params.support;
    var a = vecf(0.0);
    let list = list_of(i);
    if (list.y != NB_END) {
        for (var k = list.x; k < list.y; k++) {
            let j = nbr_at(i, k);
            add_viscosity(&a, i, xi, vi, rhoi, j, xv_of(j), h2);
        }
    } else {
        var nb = cells_around(xi);
        for (var j = next_in_cells(&nb); j != NB_END; j = next_in_cells(&nb)) {
            add_viscosity(&a, i, xi, vi, rhoi, j, xv_of(j), h2);
        }
    }
    if (scene.n > 0u) {
        a += solid_viscosity(xi, vi, rhoi, h2);
    }
    if (scene.visc_correction > 0.0) {
        // a^visc for `viscous_correction`, in the a^p mirror that no pass reads before
        // the pressure loop's first a^p pass writes it.
        store_ap(i, a, xi);
    }
    if (any(scene.gravity.v != vecf(0.0))) {
        a += scene.gravity.v;
    }
    let vsi = vi + params.dt * a;
    v_star[i] = vsi;
    store_vs(i, vsi, xi);
    // p⁰ = f·p(t − Δt): f = 0 is Algorithm 1, line 4; Ihmsen et al. 2014 (the IISPH
    // paper, [6]) start from f = 0.5 of the last substep's pressure, which the neighbour
    // search carried along with its particle (only then: from p⁰ = 0 it does not).
    // With scene.smooth_warm the warm start takes the Shepard average of p(t − Δt) that
    // `density` left in q_i: it damps the odd–even mode of the pressure (rows of the
    // lattice alternating about the hydrostatic field), which the relaxed Jacobi barely
    // sees and a plain warm start carries from substep to substep.
    let p0 = params.warm_start * select(p[i], q[i], scene.smooth_warm != 0u);
    p[i] = p0;
    let qi = p0 / (rhoi * rhoi);
    q[i] = qi;
    textureStore(q_out, texel(i), scalar_pack(qi, xi));
}

// Adds j's term of the viscous acceleration a_i, given xvj = (x_j, v_j)
// (x_ij = min_image(x_i − x_j)).
fn add_viscosity(
    a: ptr<function, vecf>,
    i: u32,
    xi: vecf,
    vi: vecf,
    rhoi: f32,
    j: u32,
    xvj: Pair,
    h2: f32,
) {
    let xij = min_image(xi - xvj.a);
    let r2 = dot(xij, xij);
    if (r2 < h2 && j != i) {
        let rhoj = textureLoad(rho_tex, texel(j), 0).x;
        let mu_sum = params.nu * (rhoi + rhoj);
        let gw = grad_w(xij, sqrt(r2));
        *a += params.mass * mu_sum / (rhoi * rhoj) * dot(xij, gw) / (r2 + params.eps_visc) * (vi - xvj.b);
    }
}

// The viscous term less its smoothing error and with the explicit step's second-order term
// (`--viscous-operator corrected`; after `predict`): Morris's a_i = ν L v_i is
// ν (∇²v + β h² ∇⁴v) + O(h⁴) over a full support (src/kernel.rs
// `laplacian_smoothing_coefficient`), and v(t + Δt) = v + Δt ν∇²v + (Δt²/2) ν² ∇⁴v + O(Δt³)
// for the viscous part, so v*_i −= Δt c L(a^visc)_i with c = β h² − ν Δt/2 (positive below
// the viscous limit Δt ≤ 0.125 h²/ν, β > 1/16) where no solid is in the scene; beside
// solids c = β h², as the particles within a support of a wall keep Morris's explicit step
// and a Δt term in the interior alone made the cavity unsteady (docs/algorithm.md); and
// L(a)_i = Σ_j m_j (ρ_i+ρ_j)/(ρ_i ρ_j) (x_ij·∇W_ij)/(|x_ij|² + 0.01h²) (a_i − a_j), Morris's
// operator with μ = ρ, over `predict`'s a^visc_j in the a^p mirror. A particle whose
// support holds a boundary particle keeps Morris's term: a^visc is missing at the wall.
@compute @workgroup_size(WG)
fn viscous_correction(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let xi = pos[i];
    let h2 = params.support * params.support;
    if (scene.n > 0u && solid_within(xi, h2)) {
        return;
    }
    let ai = load_pair_a(ap_tex, i);
    let rhoi = rho[i];
    var lap = vecf(0.0);
    let list = list_of(i);
    if (list.y != NB_END) {
        for (var k = list.x; k < list.y; k++) {
            let j = nbr_at(i, k);
            add_laplacian(&lap, i, xi, ai, rhoi, j, ap_of(j), h2);
        }
    } else {
        var nb = cells_around(xi);
        for (var j = next_in_cells(&nb); j != NB_END; j = next_in_cells(&nb)) {
            add_laplacian(&lap, i, xi, ai, rhoi, j, ap_of(j), h2);
        }
    }
    let c = scene.visc_correction - select(0.0, 0.5 * params.nu * params.dt, scene.n == 0u);
    let vsi = v_star[i] - params.dt * c * params.mass * lap;
    v_star[i] = vsi;
    store_vs(i, vsi, xi);
}

// Adds j's term of L(a)_i (before the factor m), given apj = (a_j, x_j).
fn add_laplacian(lap: ptr<function, vecf>, i: u32, xi: vecf, ai: vecf, rhoi: f32, j: u32, apj: Pair, h2: f32) {
    let xij = min_image(xi - apj.b);
    let r2 = dot(xij, xij);
    if (r2 < h2 && j != i) {
        let rhoj = textureLoad(rho_tex, texel(j), 0).x;
        let f = (rhoi + rhoj) / (rhoi * rhoj) * dot(xij, grad_w(xij, sqrt(r2))) / (r2 + params.eps_visc);
        *lap += f * (ai - apj.a);
    }
}

// Source term s_i = ρ0 − ρ*_i with ρ*_i = ρ_i + Δt Σ_j m_j (v*_i − v*_j)·∇W_ij (Eq. 23, 27),
// or, where `scene.summation` is set, the summation density at the drifted positions
// ρ*_i = Σ_j m_j W(x_ij + Δt (v*_i − v*_j)) (+ Σ_b ψ_b W(x_ib + Δt (v*_i − v_b)) with
// solids): the same plus `SourceSums.beyond`, the terms beyond first order in Δt. And the
// diagonal a_ii (Eq. 29, as the coefficient of p_i in Eq. 26):
// a_ii = −Δt² (D_i·D_i + m_i G_i)/ρ_i², D_i = Σ_j m_j ∇W_ij, G_i = Σ_j m_j |∇W_ij|².
@compute @workgroup_size(WG)
fn source(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i < params.n) {
        sd[i] = source_terms(i, pos[i]);
    }
}

// `source`, then the first Jacobi iteration from p⁰ = 0 (Algorithm 1, line 4; not under
// a warm start, nor where the box mean of s_i is removed first): every p_j is 0, so a^p
// (Eq. 24) and (Ap)_i (Eq. 26) are exactly 0 and the update of Eq. 28 needs no
// neighbours — `relax(i, x_i, 0.0)`, bit for bit, but for |ρ_err,i| = |s_i|/ρ0 (Eq. 30),
// which `finalize_first` takes from s_i. One dispatch instead of `jacobi_first`'s own.
@compute @workgroup_size(WG)
fn source_first(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let xi = pos[i];
    let d = source_terms(i, xi);
    sd[i] = d;
    _ = update_pressure(i, xi, d, 0.0); // from p_i = p⁰, which `predict` wrote
}

// (s_i, a_ii, ρ_i², 0) of particle i (see `source`).
fn source_terms(i: u32, xi: vecf) -> vec4<f32> {
    let vi = v_star[i];
    let h2 = params.support * params.support;
    var sums = SourceSums(0.0, vecf(0.0), 0.0, 0.0);
    let list = list_of(i);
    if (list.y != NB_END) {
        for (var k = list.x; k < list.y; k++) {
            let j = nbr_at(i, k);
            add_source(&sums, xi, vi, vs_of(j), h2);
        }
    } else {
        var nb = cells_around(xi);
        for (var j = next_in_cells(&nb); j != NB_END; j = next_in_cells(&nb)) {
            add_source(&sums, xi, vi, vs_of(j), h2);
        }
    }
    let div = sums.div;
    var d = sums.d;
    let g = sums.g;
    let m = params.mass;
    let rhoi = rho[i];
    var si = params.rho0 - rhoi - params.dt * m * div - m * sums.beyond;
    d *= m;
    if (scene.n > 0u) {
        // s_i − Δt Σ_b ψ_b (v*_i − v_b)·∇W_ib; a_ii with D_i + D^b_i (the reference's
        // `diagonal`, γ = 1: p_b is taken as given).
        let solid = solid_source(xi, vi, h2);
        si -= params.dt * solid.div + solid.beyond;
        d += solid.d;
    }
    if (scene.free_surface != 0u) {
        si = min(si, 0.0);
    }
    let rho2 = rhoi * rhoi;
    return vec4<f32>(si, -scene.grad_scale * params.dt * params.dt * (dot(d, d) + m * m * g) / rho2, rho2, 0.0);
}

// Adds to sums = (Σ (v*_i − v*_j)·∇W_ij, Σ ∇W_ij, Σ |∇W_ij|², and where `scene.summation`
// is set Σ [W(x_ij + δ) − W_ij − δ·∇W_ij], δ = Δt (v*_i − v*_j)), given j's texel
// vsj = (v*_j, x_j) (x_ij = min_image(x_i − x_j)).
fn add_source(sums: ptr<function, SourceSums>, xi: vecf, vi: vecf, vsj: Pair, h2: f32) {
    let xij = min_image(xi - vsj.b);
    let r2 = dot(xij, xij);
    if (r2 < h2) {
        let r = sqrt(r2);
        let gw = grad_w(xij, r);
        let vij = vi - vsj.a;
        (*sums).div += dot(vij, gw);
        if (scene.summation != 0u) {
            (*sums).beyond += beyond_first_order(xij, r, params.dt * vij, gw);
        }
        (*sums).d += gw;
        (*sums).g += dot(gw, gw);
    }
}

struct SourceSums {
    div: f32,
    d: vecf,
    g: f32,
    beyond: f32, // Σ_j [W(x_ij + δ) − W_ij − δ·∇W_ij] (`beyond_first_order`)
}

// (Σ x, max y) over the workgroup, or (Σ x, Σ y) where `sum_y`, by a fixed tree; returned
// to all invocations.
fn workgroup_reduce(t: u32, value: vec2<f32>, sum_y: bool) -> vec2<f32> {
    wg_sum[t] = value.x;
    wg_max[t] = value.y;
    workgroupBarrier();
    for (var stride = SWG / 2u; stride > 0u; stride >>= 1u) {
        if (t < stride) {
            wg_sum[t] += wg_sum[t + stride];
            let y = wg_max[t + stride];
            wg_max[t] = select(max(wg_max[t], y), wg_max[t] + y, sum_y);
        }
        workgroupBarrier();
    }
    let result = vec2<f32>(wg_sum[0], wg_max[0]);
    workgroupBarrier();
    return result;
}

// Σ_i s_i over all particles by one workgroup, in a fixed order (deterministic):
// invocation t sums s_t, s_{t+SWG}, … in turn, then the tree sums the SWG results.
fn sum_source(t: u32) -> f32 {
    var acc = 0.0;
    for (var i = t; i < params.n; i += SWG) {
        acc += sd[i].x;
    }
    return workgroup_reduce(t, vec2<f32>(acc, 0.0), false).x;
}

// (Σ_i |ρ_err,i|, max_i |ρ_err,i|) over all particles, by one workgroup, in the order
// of `sum_source`, and the residual's mean absolute deviation over ρ0 from its mean
// where `params.mean_free` is set (its mean absolute value elsewhere).
fn reduce_errors(t: u32) -> vec3<f32> {
    var acc = vec2<f32>(0.0);
    var signed = 0.0;
    for (var i = t; i < params.n; i += SWG) {
        let r = residual[i];
        let e = abs(r);
        acc = vec2<f32>(acc.x + e, max(acc.y, e));
        signed += r;
    }
    let total = workgroup_reduce(t, acc, false);
    if (params.mean_free == 0u || !relative_bound()) {
        return vec3<f32>(total, total.x / f32(params.n));
    }
    let mean = workgroup_reduce(t, vec2<f32>(signed, 0.0), false).x / f32(params.n);
    var dev = 0.0;
    for (var i = t; i < params.n; i += SWG) {
        dev += abs(residual[i] - mean);
    }
    return vec3<f32>(total, workgroup_reduce(t, vec2<f32>(dev, 0.0), false).x / f32(params.n));
}

// Whether the stop criterion has its relative bound (`conclude`).
fn relative_bound() -> bool {
    return params.relative_tolerance < 1.0;
}

// The relative bound's scale, the residual of p = 0 as `reduce_errors` measures it:
// mean |s_i − s̄|/ρ0 where `params.mean_free` is set, else mean |s_i|/ρ0 (s_i after
// `center_source`, where it runs).
fn source_scale(t: u32) -> f32 {
    var sums = vec2<f32>(0.0);
    for (var i = t; i < params.n; i += SWG) {
        let si = sd[i].x;
        sums += vec2<f32>(si, abs(si));
    }
    let total = workgroup_reduce(t, sums, true) / f32(params.n);
    if (params.mean_free == 0u) {
        return total.y / params.rho0;
    }
    var dev = 0.0;
    for (var i = t; i < params.n; i += SWG) {
        dev += abs(sd[i].x - total.x);
    }
    return workgroup_reduce(t, vec2<f32>(dev, 0.0), false).x / f32(params.n) / params.rho0;
}

// Starts the substep's Jacobi loop (`begin_substep`) and records the box mean of s_i;
// from p⁰ = 0 with the mean kept, `finalize_first` does both instead.
@compute @workgroup_size(SWG)
fn solver_begin(@builtin(local_invocation_id) lid: vec3<u32>) {
    let total = sum_source(lid.x);
    begin_substep(lid.x);
    if (lid.x == 0u) {
        state.s_mean = total / f32(params.n);
    }
}

// Invocation t of a one-workgroup pass before the loop's first a^p pass or finalize:
// resets the solver state for this substep (its row of `stats`, no iteration done) and
// arms the indirect dispatch of the loop; disarms every iteration's finalize but
// iteration 0's, which always works (its a^p pass may not run: `jacobi_first`,
// `source_first`), the others' being armed by their a^p pass.
fn begin_substep(t: u32) {
    for (var l = t; l < params.max_iterations; l += SWG) {
        fin_indirect[l] = vec4<u32>(select(0u, 1u, l == 0u), 1u, 1u, 0u);
    }
    if (t != 0u) {
        return;
    }
    state.iterations = 0u;
    state.converged = 0u;
    state.avg_err = 0.0;
    if (state.phase == 1u) {
        // DFSPH's density loop after its divergence loop: the substep's row is taken.
        state.phase = 0u;
    } else {
        state.slot = state.next_slot;
        state.next_slot = state.next_slot + 1u;
    }
    indirect[0] = workgroups_for_particles();
    indirect[1] = 1u;
    indirect[2] = 1u;
    indirect[4] = (scene.n + WG - 1u) / WG;
    indirect[5] = 1u;
    indirect[6] = 1u;
}

// Periodic compatibility (optional, `--source-mean remove`): in a closed periodic box
// the mean density is fixed at ρ0, and a uniform source — the kernel-sampling bias of
// summation density on disordered particles — is outside the range of the operator of
// Eq. 26 (a uniform pressure exerts no force), so no pressure can meet it. Removing the
// box mean makes the discrete PPE solvable.
@compute @workgroup_size(WG)
fn center_source(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i < params.n) {
        sd[i].x = sd[i].x - state.s_mean;
    }
}

// Pressure acceleration a^p_i = −Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij (Eq. 24).
@compute @workgroup_size(WG)
fn pressure_accel(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    // A working iteration arms its own `finalize` (not the final a^p after the loop).
    if (i == 0u && state.converged == 0u && state.iterations < params.max_iterations) {
        fin_indirect[state.iterations] = vec4<u32>(1u, 1u, 1u, 0u);
    }
    if (i >= params.n) {
        return;
    }
    let xi = pos[i];
    let pi_term = q[i];
    let h2 = params.support * params.support;
    var a = vecf(0.0);
    let list = list_of(i);
    if (list.y != NB_END) {
        for (var k = list.x; k < list.y; k++) {
            let j = nbr_at(i, k);
            add_accel(&a, xi, pi_term, textureLoad(q_tex, texel(j), 0), h2);
        }
    } else {
        var nb = cells_around(xi);
        for (var j = next_in_cells(&nb); j != NB_END; j = next_in_cells(&nb)) {
            add_accel(&a, xi, pi_term, textureLoad(q_tex, texel(j), 0), h2);
        }
    }
    var api = params.mass * a;
    if (scene.n > 0u) {
        // With solids the lattice's gradient correction 1/M (src/sim/solids.rs
        // `pressure_gradient_scale`), also in a_ii.
        api = scene.grad_scale * (api + solid_pressure_accel(xi, pi_term, h2));
    }
    a_p[i] = api;
    store_ap(i, api, xi);
}

// Adds j's term of a^p_i (before the factor m), given j's texel qj = (q_j, x_j)
// (`scalar_pack`).
fn add_accel(a: ptr<function, vecf>, xi: vecf, pi_term: f32, qj: vec4<f32>, h2: f32) {
    let xij = min_image(xi - scalar_vec(qj));
    let r2 = dot(xij, xij);
    if (r2 < h2) {
        *a -= (pi_term + qj.x) * grad_w(xij, sqrt(r2));
    }
}

// (Ap)_i = Δt² Σ_j m_j (a^p_i − a^p_j)·∇W_ij (Eq. 26); ρ_err,i = ((Ap)_i − s_i)/ρ0
// (Eq. 30) stored for Eq. 31 (`finalize`); relaxed Jacobi p ← p + ω (s_i − (Ap)_i)/a_ii
// (Eq. 28). Only p_i is written, and only a^p is read from neighbours, so p updates in place.
@compute @workgroup_size(WG)
fn jacobi(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i < params.n) {
        let xi = pos[i];
        let api = a_p[i];
        let h2 = params.support * params.support;
        var sum = 0.0;
        let list = list_of(i);
        if (list.y != NB_END) {
            for (var k = list.x; k < list.y; k++) {
                let j = nbr_at(i, k);
                add_ap(&sum, xi, api, ap_of(j), h2);
            }
        } else {
            var nb = cells_around(xi);
            for (var j = next_in_cells(&nb); j != NB_END; j = next_in_cells(&nb)) {
                add_ap(&sum, xi, api, ap_of(j), h2);
            }
        }
        if (scene.n > 0u) {
            relax(i, xi, params.dt * params.dt * (params.mass * sum + solid_laplacian(xi, api, h2)));
        } else {
            relax(i, xi, params.dt * params.dt * params.mass * sum);
        }
    }
}

// Adds j's term (a^p_i − a^p_j)·∇W_ij of (Ap)_i (before the factor Δt² m), given j's
// record apj = (a^p_j, x_j).
fn add_ap(sum: ptr<function, f32>, xi: vecf, api: vecf, apj: Pair, h2: f32) {
    let xij = min_image(xi - apj.b);
    let r2 = dot(xij, xij);
    if (r2 < h2) {
        *sum += dot(api - apj.a, grad_w(xij, sqrt(r2)));
    }
}

// The first iteration from p⁰ = 0 (Algorithm 1, line 4; not under a warm start): every
// p_j is 0, so a^p (Eq. 24) is exactly 0 and so is (Ap)_i (Eq. 26) — sums of zeros — and
// the iteration needs no neighbours: the `jacobi` update with (Ap)_i = 0, bit for bit what
// `pressure_accel` and `jacobi` give, for two neighbour passes fewer per substep. Its own
// dispatch only where `center_source` must change s_i first; else `source_first`.
@compute @workgroup_size(WG)
fn jacobi_first(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i < params.n) {
        relax(i, pos[i], 0.0);
    }
}

// The update of Eq. 28 of particle i (at x_i) given (Ap)_i = ap, and its |ρ_err,i| (Eq. 30);
// with a free surface only a particle left with p > 0 counts (its error is 0 otherwise).
fn relax(i: u32, xi: vecf, ap: f32) {
    let d = sd[i];
    let pi = update_pressure(i, xi, d, ap);
    let counted = scene.free_surface == 0u || pi > 0.0;
    residual[i] = select(0.0, (ap - d.x) / params.rho0, counted);
}

// |ρ_err,i| = |(Ap)_i − s_i|/ρ0 (Eq. 30).
fn density_error(ap: f32, si: f32) -> f32 {
    return abs(ap - si) / params.rho0;
}

// p_i ← p_i + ω (s_i − (Ap)_i)/a_ii (Eq. 28) and q_i = p_i/ρ_i², given d = (s_i, a_ii, ρ_i², 0);
// q_i goes into its mirror with x_i. With a free surface p_i ← max(…, 0), and p_i = 0
// where |a_ii| ≤ scene.isolated (too few neighbours to push against). Returns p_i.
fn update_pressure(i: u32, xi: vecf, d: vec4<f32>, ap: f32) -> f32 {
    if (scene.free_surface != 0u) {
        var pi = 0.0;
        if (abs(d.y) > scene.isolated) {
            pi = max(p[i] + params.omega * (d.x - ap) / d.y, 0.0);
        }
        p[i] = pi;
        let qi = pi / d.z;
        q[i] = qi;
        textureStore(q_out, texel(i), scalar_pack(qi, xi));
        return pi;
    }
    if (abs(d.y) > 1e-30) {
        let pi = p[i] + params.omega * (d.x - ap) / d.y;
        p[i] = pi;
        let qi = pi / d.z;
        q[i] = qi;
        textureStore(q_out, texel(i), scalar_pack(qi, xi));
        return pi;
    }
    return p[i];
}

// Sums the particles' errors in a fixed order (deterministic) and applies the stop
// criterion (`conclude`).
// Iteration 0's also records the relative bound's scale (`source_scale`); its invocation 0
// reads the state before the barrier of `workgroupUniformLoad`, so before `conclude`.
@compute @workgroup_size(SWG)
fn finalize(@builtin(local_invocation_id) lid: vec3<u32>) {
    let t = lid.x;
    if (t == 0u) {
        wg_first = u32(state.iterations == 0u);
    }
    let first = workgroupUniformLoad(&wg_first);
    let total = reduce_errors(t);
    if (first != 0u && relative_bound()) {
        let scale = source_scale(t);
        if (t == 0u) {
            state.s_err = scale;
        }
    }
    if (t == 0u) {
        conclude(total);
    }
}

// `solver_begin` and `finalize` of iteration 0 after `source_first`, which no pass that
// reads the solver state precedes: |ρ_err,i| with (Ap)_i = 0 (Eq. 30), as `relax` gives
// it, and the box mean of s_i (`sum_source`), both from s_i in one sweep in the order of
// `reduce_errors`; the relative bound's scale, which is this iteration's relative measure.
@compute @workgroup_size(SWG)
fn finalize_first(@builtin(local_invocation_id) lid: vec3<u32>) {
    let t = lid.x;
    begin_substep(t);
    var acc = vec2<f32>(0.0);
    var s_sum = 0.0;
    for (var i = t; i < params.n; i += SWG) {
        let si = sd[i].x;
        let e = density_error(0.0, si);
        acc = vec2<f32>(acc.x + e, max(acc.y, e));
        s_sum += si;
    }
    let total = workgroup_reduce(t, acc, false);
    let s_total = workgroup_reduce(t, vec2<f32>(s_sum, 0.0), false).x;
    var scale = 0.0;
    if (relative_bound()) {
        scale = source_scale(t);
    }
    if (t == 0u) {
        state.s_mean = s_total / f32(params.n);
        state.s_err = scale;
        conclude(vec3<f32>(total, scale));
    }
}

// Eq. 31 from total = (Σ_i |ρ_err,i|, max_i |ρ_err,i|, the relative measure of
// `reduce_errors`) and the stop criterion: Algorithm 1, line 16, and the relative bound,
// that measure below relative_tolerance times its value at p = 0 (`source_scale`), unless
// relative_tolerance ≥ 1 (no bound); at least min_iterations, at most max_iterations.
// Once it holds, the indirect workgroup count of the remaining iterations is set to zero.
fn conclude(total: vec3<f32>) {
    if (state.converged != 0u) {
        return;
    }
    let avg = total.x / f32(params.n);
    let l = state.iterations + 1u;
    state.iterations = l;
    state.avg_err = avg;
    // DFSPH's divergence loop: its own tolerance, at least one iteration.
    let divergence = state.phase == 1u;
    let tolerance = select(params.tolerance, scene.div_tolerance, divergence);
    let least = select(params.min_iterations, 1u, divergence);
    let relative = !relative_bound() || total.z < params.relative_tolerance * state.s_err;
    let met = avg < tolerance && relative;
    if ((l >= least && met) || l >= params.max_iterations) {
        state.converged = 1u;
        indirect[0] = 0u;
        indirect[4] = 0u;
    }
    let slot = state.slot;
    if (divergence) {
        stats[slot].div_iterations = l;
        stats[slot].div_err = avg;
    } else {
        stats[slot].iterations = l;
        stats[slot].avg_err = avg;
        stats[slot].s_mean = state.s_mean;
        stats[slot].max_err = total.y;
    }
}

// Particle shifting, computed on the cell-ordered start-of-substep positions (so the
// neighbour query is exact; over the density pass's neighbour lists) and applied by
// `integrate_shifted`:
// δr_i = −A h U Δt Σ_j (m_j/ρ_j) (1 + R (W_ij/W(Δx))^n) ∇W_ij, and the velocity is
// carried to the shifted position to first order, δv_i = (∇v)_i δr_i with
// (∇v)_i δr = Σ_j (m_j/ρ_j) (v_j − v_i) (∇W_ij · δr).
@compute @workgroup_size(WG)
fn shift_particles(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let xi = pos[i];
    let vi = vel[i];
    let h2 = params.support * params.support;
    var grad_c = vecf(0.0);
    let list = list_of(i);
    if (list.y != NB_END) {
        for (var k = list.x; k < list.y; k++) {
            let j = nbr_at(i, k);
            add_concentration(&grad_c, i, xi, j, min_image(xi - pos[j]), h2);
        }
    } else {
        var nb = cells_around(xi);
        for (var j = next_in_cells(&nb); j != NB_END; j = next_in_cells(&nb)) {
            add_concentration(&grad_c, i, xi, j, min_image(xi - pos[j]), h2);
        }
    }
    if (scene.n > 0u) {
        grad_c += solid_concentration(xi, h2);
    }
    let dr = -remedy.a * params.h * remedy.u * params.dt * params.mass * grad_c;
    var dv = vecf(0.0);
    if (list.y != NB_END) {
        for (var k = list.x; k < list.y; k++) {
            let j = nbr_at(i, k);
            add_velocity_carry(&dv, i, xi, vi, dr, j, min_image(xi - pos[j]), h2);
        }
    } else {
        var nb = cells_around(xi);
        for (var j = next_in_cells(&nb); j != NB_END; j = next_in_cells(&nb)) {
            add_velocity_carry(&dv, i, xi, vi, dr, j, min_image(xi - pos[j]), h2);
        }
    }
    shift[i] = Shift(dr, params.mass * dv);
}

// The solids' part of δr_i's sum (before the factor m): boundary particles count as
// fluid ones of mass ψ_b and density ρ0, Σ_b (ψ_b/m) (1 + R (W_ib/W(Δx))^n) ∇W_ib / ρ0,
// so that a particle beside a wall is not shifted into it.
fn solid_concentration(xi: vecf, h2: f32) -> vecf {
    var g = vecf(0.0);
    let cells = solid_cells(xi);
    for (var k = 0u; k < cells; k++) {
        let range = solid_range(xi, k);
        for (var b = range.x; b < range.y; b++) {
            let nb = solid_neighbor(xi, b);
            if (nb.r2 < h2) {
                let r = sqrt(nb.r2);
                let f = kernel_w(r) / remedy.w_dx;
                g += psi_of(b) / params.mass * (1.0 + remedy.r * pow(f, remedy.n)) / params.rho0 * grad_w(nb.xib, r);
            }
        }
    }
    return g;
}

// Adds (1 + R (W_ij/W(Δx))^n) ∇W_ij / ρ_j, the summand of δr_i.
fn add_concentration(grad_c: ptr<function, vecf>, i: u32, xi: vecf, j: u32, xij: vecf, h2: f32) {
    let r2 = dot(xij, xij);
    if (r2 < h2 && j != i) {
        let r = sqrt(r2);
        let f = kernel_w(r) / remedy.w_dx;
        *grad_c += (1.0 + remedy.r * pow(f, remedy.n)) / rho[j] * grad_w(xij, r);
    }
}

// Adds (v_j − v_i) (∇W_ij · δr_i) / ρ_j, the summand of δv_i.
fn add_velocity_carry(
    dv: ptr<function, vecf>,
    i: u32,
    xi: vecf,
    vi: vecf,
    dr: vecf,
    j: u32,
    xij: vecf,
    h2: f32,
) {
    let r2 = dot(xij, xij);
    if (r2 < h2 && j != i) {
        *dv += (vel[j] - vi) * (dot(grad_w(xij, sqrt(r2)), dr) / rho[j]);
    }
}

// Remeshing (Koumoutsakos 1997; Chaniotis et al. 2002): particle k goes back to lattice
// site X_k and takes the velocity interpolated there with the M4' kernel (Monaghan 1985),
// a tensor product of 1D weights with support ±2Δx, which reproduces polynomials up to
// degree 2 and so smooths the flow far less than the SPH kernel would:
// v(X_k) = Σ_j v_j M4'(X_k − x_j) / Σ_j M4'(X_k − x_j). The ±2Δx square lies inside the
// block of cells (cell ≥ support = 2.6Δx). Writes the other particle set, which the host then
// sorts again.
fn m4prime(q: f32) -> f32 {
    let a = abs(q);
    if (a < 1.0) {
        return 1.0 - 2.5 * a * a + 1.5 * a * a * a;
    }
    if (a < 2.0) {
        return 0.5 * (2.0 - a) * (2.0 - a) * (1.0 - a);
    }
    return 0.0;
}

@compute @workgroup_size(WG)
fn remesh(@builtin(global_invocation_id) gid: vec3<u32>) {
    let k = gid.x;
    if (k >= params.n) {
        return;
    }
    let xk = lattice_site(k, remedy.n_side, remedy.dx);
    let c = cell_of(xk);
    let slots = query_slots(c);
    var wsum = 0.0;
    var vsum = vecf(0.0);
    var psum = 0.0;
    var pd_sum = 0.0;
    let off = p_div_offset();
    let carry_div = arrayLength(&remesh_p) >= off + params.n;
    for (var r = 0u; r < query_runs(); r++) {
        var run = query_run(c, slots, r);
        while (run.left > 0u) {
            let j = run.j;
            let xvj = xv_of(j); // the set the search just sorted
            let q = min_image(xk - xvj.a) / remedy.dx;
            var w = 1.0;
            for (var a = 0u; a < DIM; a++) {
                w *= m4prime(q[a]);
            }
            wsum += w;
            vsum += w * xvj.b;
            psum += w * p[j];
            if (carry_div) {
                pd_sum += w * p[off + j];
            }
            run_next(&run);
        }
    }
    let ok = abs(wsum) > 1e-6;
    remesh_pos[k] = xk;
    remesh_vel[k] = select(vecf(0.0), vsum / wsum, ok);
    remesh_p[k] = select(0.0, psum / wsum, ok); // the warm start's p(t − Δt) at X_k
    remesh_id[k] = k;
    if (carry_div) {
        remesh_p[off + k] = select(0.0, pd_sum / wsum, ok); // DFSPH's divergence pressure
    }
}

// Symplectic Euler with the final pressure: v = v* + Δt a^p, x = x + Δt v, then the
// particle shift d = (δr, δv) if any, wrapped into [0, L) on the periodic axes. A particle
// that has left through a side without a wall (`gone`) stays where it is, at rest.
fn advance(i: u32, d: Shift) {
    if (any(!periodic_axes()) && gone(pos[i])) {
        vel[i] = vecf(0.0);
        return;
    }
    let v = v_star[i] + params.dt * a_p[i];
    var x = pos[i] + params.dt * v + d.dr;
    let l = params.box_size.v;
    var wrapped = x - l * floor(x / l);
    wrapped = select(wrapped, vecf(0.0), wrapped >= l);
    x = select(x, wrapped, periodic_axes());
    vel[i] = v + d.dv;
    pos[i] = x;
}

@compute @workgroup_size(WG)
fn integrate(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x < params.n) {
        advance(gid.x, Shift(vecf(0.0), vecf(0.0)));
    }
}

// `integrate` plus the shift computed by `shift_particles` (--remedy shift).
@compute @workgroup_size(WG)
fn integrate_shifted(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x < params.n) {
        advance(gid.x, shift[gid.x]);
    }
}
