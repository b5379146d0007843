// dfsph.wgsl — divergence-free SPH's divergence solve (Bender & Koschier 2015, 2017;
// after iisph.wgsl and wcsph.wgsl, whose bindings and passes it shares; src/sim/iisph.rs,
// `Solver::Dfsph`). Before the non-pressure forces, the velocity field is made
// divergence-free: the Jacobi loop of iisph.wgsl solves A p = s with the divergence source
// s_i = −Δt (Dρ/Dt)_i of the current velocities, whose pressure force then corrects v.
// Its passes bind the set's divergence pressures (the pressure buffer from
// `p_div_offset()` on) where the density solve's bind its pressures, so `p` below is
// p_div; `state.phase` = 1 marks the loop for `begin_substep` and `conclude`.

// The substep's (x, v) mirror, written where the divergence solve changes v.
@group(0) @binding(39) var xv_out: texture_storage_2d<rgba32float, write>;

// s_i = −Δt [Σ_j m (v_i − v_j)·∇W_ij + Σ_b ψ_b (v_i − v_b)·∇W_ib], the density change the
// velocities would make over Δt (with a free surface only compression: s_i ≤ 0), a_ii as
// `source_terms` gives it, and the warm start p⁰ = f·p_div(t − Δt) with q_i and its
// mirror.
@compute @workgroup_size(WG)
fn divergence_source(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let xi = pos[i];
    let vi = vel[i];
    let h2 = params.support * params.support;
    var sums = SourceSums(0.0, vecf(0.0), 0.0, 0.0);
    let list = list_of(i);
    if (list.y != NB_END) {
        for (var k = list.x; k < list.y; k++) {
            let xv = xv_of(nbr_at(i, k));
            add_source(&sums, xi, vi, Pair(xv.b, xv.a), h2);
        }
    } else {
        var nb = cells_around(xi);
        for (var j = next_in_cells(&nb); j != NB_END; j = next_in_cells(&nb)) {
            let xv = xv_of(j);
            add_source(&sums, xi, vi, Pair(xv.b, xv.a), h2);
        }
    }
    let m = params.mass;
    var si = -params.dt * m * sums.div;
    var d = m * sums.d;
    if (scene.n > 0u) {
        let solid = solid_source(xi, vi, h2);
        si -= params.dt * solid.div;
        d += solid.d;
    }
    if (scene.free_surface != 0u) {
        si = min(si, 0.0);
    }
    let rhoi = rho[i];
    let rho2 = rhoi * rhoi;
    let aii = -scene.grad_scale * params.dt * params.dt * (dot(d, d) + m * m * sums.g) / rho2;
    sd[i] = vec4<f32>(si, aii, rho2, 0.0);
    let p0 = params.warm_start * p[i];
    p[i] = p0;
    let qi = p0 / rho2;
    q[i] = qi;
    textureStore(q_out, texel(i), scalar_pack(qi, xi));
}

// One workgroup: starts the substep's row of `stats` and the divergence loop
// (`begin_substep`), then marks the loop (`state.phase`), so that `conclude` applies the
// divergence tolerance and the density loop's start keeps the row.
@compute @workgroup_size(SWG)
fn divergence_begin(@builtin(local_invocation_id) lid: vec3<u32>) {
    begin_substep(lid.x);
    if (lid.x == 0u) {
        state.s_mean = 0.0;
        state.phase = 1u;
    }
}

// v_i ← v_i + Δt a^p_i with the divergence solve's final pressure force, into the buffer
// and the (x, v) mirror that `predict` reads. A particle that has left through an open
// side stays at rest, as in `advance`.
@compute @workgroup_size(WG)
fn apply_divergence(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let xi = pos[i];
    if (any(!periodic_axes()) && gone(xi)) {
        return;
    }
    let v = vel[i] + params.dt * a_p[i];
    vel[i] = v;
    textureStore(xv_out, pair_texel(i, 0u), pair_lo(xi, v));
    if (PAIR_TEXELS > 1u) {
        textureStore(xv_out, pair_texel(i, 1u), pair_hi(xi, v));
    }
}
