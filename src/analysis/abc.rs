//! The Arnold–Beltrami–Childress (ABC) flow: an exact solution of the incompressible
//! Navier–Stokes equations in the triply periodic cube [0, 2π]³, the 3D counterpart of the
//! 2D Taylor–Green vortex as a validation case (Dombre et al. 1986, J. Fluid Mech. 167):
//!
//! ```text
//! u(x, t) = e^(−νt) (A sin z + C cos y,  B sin x + A cos z,  C sin y + B cos x),
//! p(x, t) = −ρ |u|² / 2   (up to a constant).
//! ```
//!
//! u is a Beltrami field, ∇ × u = u, with ∇·u = 0 and ∇²u = −u. So u·∇u = ∇(|u|²/2) − u × ω
//! = ∇(|u|²/2): the pressure cancels the advection, and the viscous term alone decays the
//! field, ∂u/∂t = ν∇²u = −νu. The kinetic energy per unit mass, averaged over the cube, is
//! (A² + B² + C²)/2 · e^(−2νt), so it decays at the rate −2ν.

/// The flow's amplitudes A, B, C.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Abc {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl Abc {
    /// A = B = C = 1.
    pub const UNIT: Abc = Abc { a: 1.0, b: 1.0, c: 1.0 };

    /// u(x, t) at viscosity ν.
    pub fn velocity(&self, x: [f64; 3], t: f64, nu: f64) -> [f64; 3] {
        let [x, y, z] = x;
        let decay = (-nu * t).exp();
        [
            decay * (self.a * z.sin() + self.c * y.cos()),
            decay * (self.b * x.sin() + self.a * z.cos()),
            decay * (self.c * y.sin() + self.b * x.cos()),
        ]
    }

    /// p(x, t) = −ρ0 |u|²/2, the pressure whose mean over the cube is
    /// −ρ0 ⟨|u|²⟩/2 (`mean_kinetic_energy`).
    pub fn pressure(&self, x: [f64; 3], t: f64, nu: f64, rho0: f64) -> f64 {
        let u = self.velocity(x, t, nu);
        -0.5 * rho0 * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
    }

    /// ⟨|u|²/2⟩ over the cube at time t: (A² + B² + C²)/2 · e^(−2νt).
    pub fn mean_kinetic_energy(&self, t: f64, nu: f64) -> f64 {
        0.5 * (self.a * self.a + self.b * self.b + self.c * self.c) * (-2.0 * nu * t).exp()
    }
}
