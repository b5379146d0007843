// wcsph.wgsl — weakly compressible SPH's pressure (after iisph.wgsl, whose bindings and
// passes it shares; src/sim/iisph.rs, `Solver::Wcsph`): the equation of state takes the
// place of the Jacobi loop. A substep is `density`, `predict` (v* = v + Δt (a^visc + g)),
// `state_equation`, `state_stats`, the walls' p_b (`solid_pressure`), a^p (Eq. 24) and
// `integrate`: symplectic Euler with the pressure of the substep's start positions.

// γ of Tait's equation (twin of `TAIT_GAMMA` in src/config.rs).
const TAIT_GAMMA: u32 = 7u;

// Tait's equation of state p_i = B ((ρ_i/ρ0)^γ − 1), B = ρ0 c0²/γ (the paper's Eq. 20 is
// its linear form, k (ρ/ρ0 − 1)). Written (ρ/ρ0)^γ − 1 = e Σ_{k<γ} (ρ/ρ0)^k with
// e = (ρ_i − ρ0)/ρ0, which keeps f32's relative precision where ρ_i ≈ ρ0 (the power less
// one would cancel it). With a free surface ρ_i is taken as max(ρ_i, ρ0), so p ≥ 0: a
// surface particle's missing neighbours are no tension (SPlisHSPlasH
// `TimeStepWCSPH::step`). Stores p_i, q_i = p_i/ρ_i² (and its mirror, with x_i) and e,
// the density error of the pressure, in `residual` for `state_stats`.
@compute @workgroup_size(WG)
fn state_equation(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let rhoi = rho[i];
    var r = rhoi;
    if (scene.free_surface != 0u) {
        r = max(r, params.rho0);
    }
    let x = r / params.rho0;
    let e = (r - params.rho0) / params.rho0;
    var powers = 1.0;
    for (var k = 1u; k < TAIT_GAMMA; k++) {
        powers = powers * x + 1.0;
    }
    let pi = params.stiffness * e * powers;
    p[i] = pi;
    let qi = pi / (rhoi * rhoi);
    q[i] = qi;
    textureStore(q_out, texel(i), scalar_pack(qi, pos[i]));
    residual[i] = e;
}

// One workgroup after `state_equation`: starts the substep's row of `stats`
// (`begin_substep`) and records its density errors, Σ_i |e_i|/n and max_i |e_i| in the
// order of `reduce_errors`, with no iteration; marks the solver state converged, so that
// the a^p pass arms no finalize.
@compute @workgroup_size(SWG)
fn state_stats(@builtin(local_invocation_id) lid: vec3<u32>) {
    let t = lid.x;
    begin_substep(t);
    let total = reduce_errors(t);
    if (t == 0u) {
        let avg = total.x / f32(params.n);
        state.avg_err = avg;
        state.converged = 1u;
        stats[state.slot] = Stat(0u, avg, 0.0, total.y, 0u, 0.0);
    }
}
