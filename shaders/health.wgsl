// health.wgsl — the per-substep health check (after common.wgsl; see src/sim/health.rs):
// after each substep, counts the particles whose position, velocity, pressure or density
// is not finite, and sums the momentum Σ m v and kinetic energy Σ ½ m |v|² and takes the
// largest finite speed. `health_partials` reduces each workgroup in a fixed tree;
// `health_finalize` (one workgroup) sums the partials in a fixed order and appends the
// row to `rows` at `counter.next_slot` (reset by the host before each frame). Integer
// counts and fixed-order sums: the rows are deterministic. No CPU round trip: the rows are
// copied out with the frame's solver statistics.

struct HealthRow {
    bad_pos: u32,         // particles with a non-finite position component
    bad_vel: u32,         // … velocity
    bad_p: u32,           // … pressure
    bad_rho: u32,         // … density
    momentum: vec2<f32>,  // Σ m v
    max_speed: f32,       // largest finite |v|
    kinetic: f32,         // Σ ½ m |v|²
}

struct Counter {
    next_slot: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(1) var<storage, read_write> pos: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read_write> rho: array<f32>;
@group(0) @binding(4) var<storage, read_write> p: array<f32>;
@group(0) @binding(5) var<storage, read_write> partials: array<HealthRow>;
@group(0) @binding(6) var<storage, read_write> rows: array<HealthRow>;
@group(0) @binding(7) var<storage, read_write> counter: Counter;

var<workgroup> wg_count: array<vec4<u32>, WG>;
var<workgroup> wg_sum: array<vec4<f32>, WG>; // momentum.xy, max speed, kinetic energy

// Infinity or NaN, by the exponent bits (comparisons such as x != x may be folded away).
fn non_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) == 0x7f800000u;
}

// Tree reduction of (counts, sums) over the workgroup; the result is in slot 0.
fn reduce(t: u32, c: vec4<u32>, f: vec4<f32>) {
    wg_count[t] = c;
    wg_sum[t] = f;
    workgroupBarrier();
    for (var stride = WG / 2u; stride > 0u; stride >>= 1u) {
        if (t < stride) {
            wg_count[t] += wg_count[t + stride];
            let a = wg_sum[t];
            let b = wg_sum[t + stride];
            wg_sum[t] = vec4<f32>(a.xy + b.xy, max(a.z, b.z), a.w + b.w);
        }
        workgroupBarrier();
    }
}

fn row_of(c: vec4<u32>, f: vec4<f32>) -> HealthRow {
    return HealthRow(c.x, c.y, c.z, c.w, f.xy, f.z, f.w);
}

@compute @workgroup_size(WG)
fn health_partials(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let i = gid.x;
    var c = vec4<u32>(0u);
    var f = vec4<f32>(0.0);
    if (i < params.n) {
        let x = pos[i];
        let v = vel[i];
        c = vec4<u32>(
            u32(non_finite(x.x) || non_finite(x.y)),
            u32(non_finite(v.x) || non_finite(v.y)),
            u32(non_finite(p[i])),
            u32(non_finite(rho[i])),
        );
        let m = params.mass;
        let v2 = dot(v, v);
        let speed = sqrt(v2);
        f = vec4<f32>(m * v, select(speed, 0.0, non_finite(speed)), 0.5 * m * v2);
    }
    reduce(lid.x, c, f);
    if (lid.x == 0u) {
        partials[wid.x] = row_of(wg_count[0], wg_sum[0]);
    }
}

@compute @workgroup_size(WG)
fn health_finalize(@builtin(local_invocation_id) lid: vec3<u32>) {
    let t = lid.x;
    let groups = (params.n + WG - 1u) / WG;
    var c = vec4<u32>(0u);
    var f = vec4<f32>(0.0);
    for (var k = t; k < groups; k += WG) {
        let r = partials[k];
        c += vec4<u32>(r.bad_pos, r.bad_vel, r.bad_p, r.bad_rho);
        f = vec4<f32>(f.xy + r.momentum, max(f.z, r.max_speed), f.w + r.kinetic);
    }
    reduce(t, c, f);
    if (t == 0u) {
        let slot = counter.next_slot;
        if (slot < arrayLength(&rows)) {
            rows[slot] = row_of(wg_count[0], wg_sum[0]);
        }
        counter.next_slot = slot + 1u;
    }
}
