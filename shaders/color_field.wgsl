// color_field.wgsl — the scalar each disc is coloured by, per particle slot of the drawn
// set, its range, and the disc's colour (src/render/field.rs). Prepended with common.wgsl,
// query.wgsl, solids.wgsl and palette.wgsl. Runs after a
// frame's substeps, on the frame's final positions, with the neighbour table of the last
// substep's search: a particle has moved by |v|·Δt since, so a neighbour within the
// support could be missed only at r > cell − |v|Δt ≥ support − |v|Δt, where W and ∇W are
// within (|v|Δt/h)² of zero.

struct FieldParams {
    mode: u32,  // MODE_*
    _pad: u32,
    lo: f32,  // a fixed range (`color_fixed`; the host picks the passes by the range)
    hi: f32,
}

const MODE_SPEED: u32 = 0u;
const MODE_PRESSURE: u32 = 1u;
const MODE_DENSITY: u32 = 2u;
const MODE_VORTICITY: u32 = 3u;

@group(0) @binding(1) var<storage, read> pos: array<vecf>;
@group(0) @binding(2) var<storage, read> vel: array<vecf>;
@group(0) @binding(3) var<storage, read> cell_range: array<vec2<u32>>;
@group(0) @binding(4) var<storage, read> pressure: array<f32>;
@group(0) @binding(5) var<storage, read_write> rho: array<f32>;    // summation density of the drawn positions
@group(0) @binding(6) var<storage, read_write> field: array<f32>;  // the colour scalar
@group(0) @binding(7) var<storage, read_write> range: array<f32>;  // [lo, hi]
@group(0) @binding(8) var<uniform> fp: FieldParams;
// What the discs are drawn in: each one's palette index (palette.wgsl).
@group(0) @binding(10) var<storage, read_write> colors: array<u32>;

// ρ_i = Σ_j m W_ij + Σ_b ψ_b W_ib over the drawn positions (itself included), as the
// solver's density.
@compute @workgroup_size(WG)
fn color_density(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let xi = pos[i];
    let c = cell_of(xi);
    let slots = query_slots(c);
    let h2 = params.support * params.support;
    var sum = 0.0;
    for (var r = 0u; r < query_runs(); r++) {
        var run = query_run(c, slots, r);
        while (run.left > 0u) {
            let j = run.j;
            // min_image, not run_image: the positions moved since the table was built.
            let xij = min_image(xi - pos[j]);
            let r2 = dot(xij, xij);
            if (r2 < h2) {
                sum += kernel_w(sqrt(r2));
            }
            run_next(&run);
        }
    }
    var rhoi = params.mass * sum;
    if (scene.n > 0u) {
        rhoi += solid_density(xi, h2);
    }
    rho[i] = rhoi;
}

// ω_i = Σ_j (m/ρ_j) ∇_i W_ij × (v_j − v_i), which for a linear field is exactly ∇ × v
// where the kernel sums are complete; shown as `curl_scalar` (2D: ω_z = ∂v_y/∂x −
// ∂v_x/∂y; 3D: |ω|).
fn vorticity(i: u32) -> f32 {
    let xi = pos[i];
    let vi = vel[i];
    let c = cell_of(xi);
    let slots = query_slots(c);
    let h2 = params.support * params.support;
    var w = curlf(0.0);
    for (var r = 0u; r < query_runs(); r++) {
        var run = query_run(c, slots, r);
        while (run.left > 0u) {
            let j = run.j;
            // min_image, not run_image: the positions moved since the table was built.
            let xij = min_image(xi - pos[j]);
            let r2 = dot(xij, xij);
            if (r2 < h2 && j != i) {
                let g = grad_w(xij, sqrt(r2));
                let dv = vel[j] - vi;
                w += params.mass / rho[j] * cross_d(g, dv);
            }
            run_next(&run);
        }
    }
    return curl_scalar(w);
}

fn scalar_of(i: u32) -> f32 {
    var f = length(vel[i]);
    if (fp.mode == MODE_PRESSURE) {
        f = pressure[i];
    } else if (fp.mode == MODE_DENSITY) {
        f = rho[i];
    } else if (fp.mode == MODE_VORTICITY) {
        f = vorticity(i);
    }
    return f;
}

// The scalar of every slot, for `reduce_range` and `color_rgba` (an automatic range).
@compute @workgroup_size(WG)
fn color_scalar(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    field[i] = scalar_of(i);
}

// A fixed range: the scalar and its colour in one pass (the range buffer holds
// [fp.lo, fp.hi] from the start; no reduction).
@compute @workgroup_size(WG)
fn color_fixed(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let f = scalar_of(i);
    field[i] = f;
    colors[i] = map_index(f, fp.lo, fp.hi);
}

fn is_finite(x: f32) -> bool {
    // Exponent bits, as health.wgsl: implementations may assume no inf/NaN in arithmetic.
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

var<workgroup> lo_part: array<f32, SWG>;
var<workgroup> hi_part: array<f32, SWG>;

// One workgroup (SWG invocations: few on a CPU adapter, where a shader with barriers runs
// as one fibre per lane group): min and max of the finite field values, in a fixed order
// (deterministic). A degenerate range [v, v] (a uniform field; an all-non-finite one counts
// as v = 0) is widened to v ± 1 % of |v|, or to [−1, 1] for v = 0, so that the colour
// map and its bar still span an interval. Automatic ranges only.
@compute @workgroup_size(SWG)
fn reduce_range(@builtin(local_invocation_id) lid: vec3<u32>) {
    let t = lid.x;
    var lo = 3.4e38;
    var hi = -3.4e38;
    for (var i = t; i < params.n; i += SWG) {
        let f = field[i];
        if (is_finite(f)) {
            lo = min(lo, f);
            hi = max(hi, f);
        }
    }
    lo_part[t] = lo;
    hi_part[t] = hi;
    workgroupBarrier();
    for (var s = SWG / 2u; s > 0u; s = s / 2u) {
        if (t < s) {
            lo_part[t] = min(lo_part[t], lo_part[t + s]);
            hi_part[t] = max(hi_part[t], hi_part[t + s]);
        }
        workgroupBarrier();
    }
    if (t == 0u) {
        var r = vec2<f32>(lo_part[0], hi_part[0]);
        if (r.x > r.y) {
            r = vec2<f32>(0.0, 0.0);
        }
        if (r.x == r.y) {
            let w = select(0.01 * abs(r.x), 1.0, r.x == 0.0);
            r = vec2<f32>(r.x - w, r.y + w);
        }
        range[0] = r.x;
        range[1] = r.y;
    }
}

// The palette index of every disc: its scalar on the range, quantised onto the colour map's
// steps, once per particle (the vertex stage reads it instead of computing it at each of 3
// vertices).
@compute @workgroup_size(WG)
fn color_rgba(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    colors[i] = map_index(field[i], range[0], range[1]);
}
