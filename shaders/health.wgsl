// health.wgsl — the per-substep health check (after common.wgsl; see src/sim/health.rs):
// after each substep, counts the particles whose position, velocity, pressure or density
// is not finite, and sums the momentum Σ m v and kinetic energy Σ ½ m |v|² and takes the
// largest finite speed, in one workgroup (`health_row`: invocation t takes particles t,
// t + SWG, … in turn, then a fixed tree combines the SWG results; no pass over all
// particles with a barrier, which lavapipe runs as one fibre per 8 lanes) and appends the
// row to `rows` at `counter.next_slot` (reset by the host before each frame). It also
// counts the fluid particles outside the domain on a bounded axis: through a wall (a
// leak) or through a side without one (lost, e.g. over an open top). Integer
// counts and fixed-order sums: the rows are deterministic. No CPU round trip: the rows are
// copied out with the frame's solver statistics.

struct HealthRow {
    bad_pos: u32,         // particles with a non-finite position component
    bad_vel: u32,         // … velocity
    bad_p: u32,           // … pressure
    bad_rho: u32,         // … density
    momentum: UniformVecf, // Σ m v (16 bytes in either dimension: one layout)
    max_speed: f32,       // largest finite |v|
    kinetic: f32,         // Σ ½ m |v|²
    lost: u32,            // outside the domain through a side without a wall
    leaked: u32,          // outside the domain through a wall
}

struct Counter {
    next_slot: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(1) var<storage, read_write> pos: array<vecf>;
@group(0) @binding(2) var<storage, read_write> vel: array<vecf>;
@group(0) @binding(3) var<storage, read_write> rho: array<f32>;
@group(0) @binding(4) var<storage, read_write> p: array<f32>;
@group(0) @binding(6) var<storage, read_write> rows: array<HealthRow>;
@group(0) @binding(7) var<storage, read_write> counter: Counter;

var<workgroup> wg_count: array<vec4<u32>, SWG>;
var<workgroup> wg_momentum: array<vecf, SWG>;
var<workgroup> wg_sum: array<vec2<f32>, SWG>; // max speed, kinetic energy
var<workgroup> wg_out: array<vec2<u32>, SWG>; // lost, leaked

// Infinity or NaN, by the exponent bits (comparisons such as x != x may be folded away).
fn non_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) == 0x7f800000u;
}

// Any component of v non-finite.
fn any_non_finite(v: vecf) -> bool {
    return any((bitcast<vecu>(v) & vecu(0x7f800000u)) == vecu(0x7f800000u));
}

// Where x lies: (0, 0) inside the domain or on a periodic axis; (1, 0) outside through a
// side without a wall (`gone`: over an open top, say);
// (0, 1) through a wall: beyond its surface by more than params.leak_margin, the wall's
// thickness, and through no open side. (A particle inside a wall's layers is pushed back
// by their pressure; `validate` counts those past the first layer as penetrations.)
fn outside(x: vecf) -> vec2<u32> {
    if (gone(x)) {
        return vec2<u32>(1u, 0u);
    }
    let m = vecf(params.leak_margin);
    let beyond = ((x < -m) & wall_low()) | ((x > params.box_size.v + m) & wall_high());
    let walled = any(!periodic_axes() & beyond);
    return vec2<u32>(0u, u32(walled));
}

// Tree reduction of (counts, momentum, (max speed, energy), outside) over the workgroup;
// the result is in slot 0.
fn reduce(t: u32, c: vec4<u32>, mv: vecf, f: vec2<f32>, o: vec2<u32>) {
    wg_count[t] = c;
    wg_momentum[t] = mv;
    wg_sum[t] = f;
    wg_out[t] = o;
    workgroupBarrier();
    for (var stride = SWG / 2u; stride > 0u; stride >>= 1u) {
        if (t < stride) {
            wg_count[t] += wg_count[t + stride];
            wg_out[t] += wg_out[t + stride];
            wg_momentum[t] += wg_momentum[t + stride];
            let a = wg_sum[t];
            let b = wg_sum[t + stride];
            wg_sum[t] = vec2<f32>(max(a.x, b.x), a.y + b.y);
        }
        workgroupBarrier();
    }
}

fn row_of(c: vec4<u32>, mv: vecf, f: vec2<f32>, o: vec2<u32>) -> HealthRow {
    var momentum: UniformVecf;
    momentum.v = mv;
    return HealthRow(c.x, c.y, c.z, c.w, momentum, f.x, f.y, o.x, o.y);
}

@compute @workgroup_size(SWG)
fn health_row(@builtin(local_invocation_id) lid: vec3<u32>) {
    let t = lid.x;
    let m = params.mass;
    var c = vec4<u32>(0u);
    var mv = vecf(0.0);
    var f = vec2<f32>(0.0);
    var o = vec2<u32>(0u);
    for (var i = t; i < params.n; i += SWG) {
        let x = pos[i];
        o += outside(x);
        let v = vel[i];
        c += vec4<u32>(
            u32(any_non_finite(x)),
            u32(any_non_finite(v)),
            u32(non_finite(p[i])),
            u32(non_finite(rho[i])),
        );
        let v2 = dot(v, v);
        let speed = sqrt(v2);
        mv += m * v;
        f = vec2<f32>(max(f.x, select(speed, 0.0, non_finite(speed))), f.y + 0.5 * m * v2);
    }
    reduce(t, c, mv, f, o);
    if (t == 0u) {
        let slot = counter.next_slot;
        if (slot < arrayLength(&rows)) {
            rows[slot] = row_of(wg_count[0], wg_momentum[0], wg_sum[0], wg_out[0]);
        }
        counter.next_slot = slot + 1u;
    }
}
