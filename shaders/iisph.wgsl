// iisph.wgsl — one IISPH substep (paper §5–6, Algorithm 1) on particles already sorted by
// cell (after common.wgsl). Neighbours of i: every j in the 3×3 cells with periodic
// minimum-image distance r < support; x_ij = x_i − x_j, ∇W_ij = ∇_i W(x_ij).

struct SolverState {
    iterations: u32, // Jacobi iterations done in this substep
    converged: u32,  // 1 once the stop criterion held
    avg_err: f32,    // ρ_avg,err of the last iteration (Eq. 31)
    slot: u32,       // this substep's row in `stats`
    next_slot: u32,  // reset to 0 by the host before each frame
    s_mean: f32,     // box mean of s_i (periodic compatibility, see `center_source`)
    _pad1: u32,
    _pad2: u32,
}

struct Stat {
    iterations: u32,
    avg_err: f32,
    s_mean: f32,
    _pad1: u32,
}

@group(0) @binding(1) var<storage, read_write> pos: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read_write> cell_range: array<vec2<u32>>;
@group(0) @binding(4) var<storage, read_write> rho: array<f32>;
@group(0) @binding(5) var<storage, read_write> v_star: array<vec2<f32>>;
@group(0) @binding(6) var<storage, read_write> s: array<f32>;
@group(0) @binding(7) var<storage, read_write> a_ii: array<f32>;
@group(0) @binding(8) var<storage, read_write> p: array<f32>;
@group(0) @binding(9) var<storage, read_write> a_p: array<vec2<f32>>;
@group(0) @binding(10) var<storage, read_write> partials: array<f32>;
@group(0) @binding(11) var<storage, read_write> state: SolverState;
@group(0) @binding(12) var<storage, read_write> indirect: array<u32, 3>;
@group(0) @binding(13) var<storage, read_write> stats: array<Stat>;

var<workgroup> wg_sum: array<f32, WG>;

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
    let cells = neighbour_cells(cell_of(xi));
    let h2 = params.support * params.support;
    var sum = 0.0;
    for (var c = 0u; c < 9u; c++) {
        let range = cell_range[cells[c]];
        for (var j = range.x; j < range.y; j++) {
            let xij = min_image(xi - pos[j]);
            let r2 = dot(xij, xij);
            if (r2 < h2) {
                sum += kernel_w(sqrt(r2));
            }
        }
    }
    rho[i] = params.mass * sum;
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
    let cells = neighbour_cells(cell_of(xi));
    let h2 = params.support * params.support;
    var a = vec2<f32>(0.0);
    for (var c = 0u; c < 9u; c++) {
        let range = cell_range[cells[c]];
        for (var j = range.x; j < range.y; j++) {
            let xij = min_image(xi - pos[j]);
            let r2 = dot(xij, xij);
            if (r2 < h2 && j != i) {
                let rhoj = rho[j];
                let mu_sum = params.nu * (rhoi + rhoj);
                let gw = grad_w(xij, sqrt(r2));
                a += params.mass * mu_sum / (rhoi * rhoj) * dot(xij, gw) / (r2 + params.eps_visc) * (vi - vel[j]);
            }
        }
    }
    v_star[i] = vi + params.dt * a;
}

// Source term s_i = ρ0 − ρ_i − Δt Σ_j m_j (v*_i − v*_j)·∇W_ij (Eq. 23, 27) and the
// diagonal a_ii (Eq. 29, as the coefficient of p_i in Eq. 26):
// a_ii = −Δt² (D_i·D_i + m_i G_i)/ρ_i², D_i = Σ_j m_j ∇W_ij, G_i = Σ_j m_j |∇W_ij|².
@compute @workgroup_size(WG)
fn source(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let i = gid.x;
    var si = 0.0;
    if (i < params.n) {
        si = source_and_diagonal(i);
    }
    let total = workgroup_sum(lid.x, si);
    if (lid.x == 0u) {
        partials[wid.x] = total;
    }
}

fn source_and_diagonal(i: u32) -> f32 {
    let xi = pos[i];
    let vi = v_star[i];
    let cells = neighbour_cells(cell_of(xi));
    let h2 = params.support * params.support;
    var div = 0.0;
    var d = vec2<f32>(0.0);
    var g = 0.0;
    for (var c = 0u; c < 9u; c++) {
        let range = cell_range[cells[c]];
        for (var j = range.x; j < range.y; j++) {
            let xij = min_image(xi - pos[j]);
            let r2 = dot(xij, xij);
            if (r2 < h2) {
                let gw = grad_w(xij, sqrt(r2));
                div += dot(vi - v_star[j], gw);
                d += gw;
                g += dot(gw, gw);
            }
        }
    }
    let m = params.mass;
    let rhoi = rho[i];
    let si = params.rho0 - rhoi - params.dt * m * div;
    s[i] = si;
    d *= m;
    a_ii[i] = -params.dt * params.dt * (dot(d, d) + m * m * g) / (rhoi * rhoi);
    p[i] = 0.0; // p⁰ = 0 (Algorithm 1, line 4)
    return si;
}

// Sum of `value` over the workgroup (a fixed tree: deterministic); valid in thread 0,
// returned to all. Every invocation of the workgroup must call it.
fn workgroup_sum(t: u32, value: f32) -> f32 {
    wg_sum[t] = value;
    workgroupBarrier();
    for (var stride = WG / 2u; stride > 0u; stride >>= 1u) {
        if (t < stride) {
            wg_sum[t] += wg_sum[t + stride];
        }
        workgroupBarrier();
    }
    return wg_sum[0];
}

// Sum of the per-workgroup partials in a fixed order, by one workgroup.
fn sum_partials(t: u32) -> f32 {
    var sum = 0.0;
    for (var k = t; k < workgroups_for_particles(); k += WG) {
        sum += partials[k];
    }
    return workgroup_sum(t, sum);
}

// Resets the solver state for this substep, arms the indirect dispatch of the loop and
// records the box mean of s_i (from the partials of `source`).
@compute @workgroup_size(WG)
fn solver_begin(@builtin(local_invocation_id) lid: vec3<u32>) {
    let total = sum_partials(lid.x);
    if (lid.x != 0u) {
        return;
    }
    state.s_mean = total / f32(params.n);
    state.iterations = 0u;
    state.converged = 0u;
    state.avg_err = 0.0;
    state.slot = state.next_slot;
    state.next_slot = state.next_slot + 1u;
    indirect[0] = workgroups_for_particles();
    indirect[1] = 1u;
    indirect[2] = 1u;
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
        s[i] = s[i] - state.s_mean;
    }
}

// Pressure acceleration a^p_i = −Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij (Eq. 24).
@compute @workgroup_size(WG)
fn pressure_accel(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let xi = pos[i];
    let rhoi = rho[i];
    let pi_term = p[i] / (rhoi * rhoi);
    let cells = neighbour_cells(cell_of(xi));
    let h2 = params.support * params.support;
    var a = vec2<f32>(0.0);
    for (var c = 0u; c < 9u; c++) {
        let range = cell_range[cells[c]];
        for (var j = range.x; j < range.y; j++) {
            let xij = min_image(xi - pos[j]);
            let r2 = dot(xij, xij);
            if (r2 < h2) {
                let rhoj = rho[j];
                a -= (pi_term + p[j] / (rhoj * rhoj)) * grad_w(xij, sqrt(r2));
            }
        }
    }
    a_p[i] = params.mass * a;
}

// (Ap)_i = Δt² Σ_j m_j (a^p_i − a^p_j)·∇W_ij (Eq. 26); ρ_err,i = ((Ap)_i − s_i)/ρ0
// (Eq. 30) summed per workgroup for Eq. 31; relaxed Jacobi p ← p + ω (s_i − (Ap)_i)/a_ii
// (Eq. 28). Only p_i is written, and only a^p is read from neighbours, so p updates in place.
@compute @workgroup_size(WG)
fn jacobi(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let i = gid.x;
    var err = 0.0;
    if (i < params.n) {
        let xi = pos[i];
        let api = a_p[i];
        let cells = neighbour_cells(cell_of(xi));
        let h2 = params.support * params.support;
        var sum = 0.0;
        for (var c = 0u; c < 9u; c++) {
            let range = cell_range[cells[c]];
            for (var j = range.x; j < range.y; j++) {
                let xij = min_image(xi - pos[j]);
                let r2 = dot(xij, xij);
                if (r2 < h2) {
                    sum += dot(api - a_p[j], grad_w(xij, sqrt(r2)));
                }
            }
        }
        let ap = params.dt * params.dt * params.mass * sum;
        let si = s[i];
        err = abs(ap - si) / params.rho0;
        let aii = a_ii[i];
        if (abs(aii) > 1e-30) {
            p[i] = p[i] + params.omega * (si - ap) / aii;
        }
    }
    let total = workgroup_sum(lid.x, err);
    if (lid.x == 0u) {
        partials[wid.x] = total;
    }
}

// Sums the per-workgroup errors in a fixed order (deterministic), applies the stop
// criterion (Algorithm 1, line 16; at least min_iterations, at most max_iterations) and,
// once it holds, sets the indirect workgroup count of the remaining iterations to zero.
@compute @workgroup_size(WG)
fn finalize(@builtin(local_invocation_id) lid: vec3<u32>) {
    let total = sum_partials(lid.x);
    if (lid.x == 0u && state.converged == 0u) {
        let avg = total / f32(params.n);
        let l = state.iterations + 1u;
        state.iterations = l;
        state.avg_err = avg;
        if ((l >= params.min_iterations && avg < params.tolerance) || l >= params.max_iterations) {
            state.converged = 1u;
            indirect[0] = 0u;
        }
        stats[state.slot] = Stat(l, avg, state.s_mean, 0u);
    }
}

// Symplectic Euler with the final pressure: v = v* + Δt a^p, x = x + Δt v, wrapped into [0, L)².
@compute @workgroup_size(WG)
fn integrate(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let v = v_star[i] + params.dt * a_p[i];
    var x = pos[i] + params.dt * v;
    let l = params.box_size;
    x = x - l * floor(x / l);
    x = select(x, vec2<f32>(0.0), x >= vec2<f32>(l));
    vel[i] = v;
    pos[i] = x;
}
