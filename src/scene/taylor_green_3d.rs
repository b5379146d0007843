//! The 3D Taylor–Green vortex (Taylor & Green 1937; Brachet et al. 1983, J. Fluid Mech.
//! 130): the initial state of the periodic cube [0, 2π]³ that breaks down into
//! turbulence, the standard test of a solver's kinetic-energy dissipation −dE/dt (no
//! closed form after t = 0). With the velocity scale V0 and the density ρ0,
//!
//! ```text
//! u = V0 ( sin x cos y cos z,  −cos x sin y cos z,  0 ),
//! p = p0 + ρ0 V0² / 16 · (cos 2x + cos 2y)(cos 2z + 2),
//! ```
//!
//! the pressure that keeps the field divergence-free, ∇²p = −ρ0 ∂_i u_j ∂_j u_i. The mean
//! kinetic energy per unit mass is V0²/8 and the Reynolds number Re = V0 L / ν with L = 1.

/// The initial velocity at x.
pub fn velocity(x: [f64; 3], v0: f64) -> [f64; 3] {
    let [x, y, z] = x;
    [v0 * x.sin() * y.cos() * z.cos(), -v0 * x.cos() * y.sin() * z.cos(), 0.0]
}

/// The initial pressure at x, less p0.
pub fn pressure(x: [f64; 3], v0: f64, rho0: f64) -> f64 {
    let [x, y, z] = x;
    rho0 * v0 * v0 / 16.0 * ((2.0 * x).cos() + (2.0 * y).cos()) * ((2.0 * z).cos() + 2.0)
}

/// ⟨|u|²/2⟩ over the cube at t = 0.
pub fn mean_kinetic_energy(v0: f64) -> f64 {
    v0 * v0 / 8.0
}

/// The side³ cell-centred lattice of the periodic cube [0, 2π)³: ((i + 0.5) dx,
/// (j + 0.5) dx, (k + 0.5) dx), dx = 2π/side, x fastest, then y (the 3D twin of
/// `taylor_green::initial_positions`).
pub fn cube_positions(side: u32) -> Vec<[f64; 3]> {
    let dx = std::f64::consts::TAU / f64::from(side);
    let s = side as usize;
    (0..s * s * s).map(|k| [k % s, (k / s) % s, k / (s * s)].map(|c| (c as f64 + 0.5) * dx)).collect()
}
