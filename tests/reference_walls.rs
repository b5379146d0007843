//! The CPU f64 wall reference (src/reference/walls): its periodic special case against the
//! periodic reference, the exactness of a_ii with boundary neighbours, Akinci volumes,
//! moving walls, the free-surface clamp, and the hydrostatic tank for each boundary
//! pressure treatment (`cargo test --release --test reference_walls -- --nocapture`
//! prints the measured numbers).

use iisph::kernel::H_OVER_DX;
use iisph::reference::walls::pairs::Neighbors;
use iisph::reference::walls::solve::{pressure_acceleration, pressure_laplacian, System};
use iisph::reference::walls::{
    self, layout, passes, Boundary, BoundaryPressure, Domain, WallDiagonal, WallParams, WallStep,
};
use iisph::reference::{substep_from, RefParams};
use iisph::scene::taylor_green::{initial_positions, Lattice, BOX_SIZE};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

const TREATMENTS: [(BoundaryPressure, WallDiagonal); 3] = [
    (BoundaryPressure::FluidPressure, WallDiagonal::Exact),
    (BoundaryPressure::Mirrored, WallDiagonal::Exact),
    (BoundaryPressure::FluidPressure, WallDiagonal::WithWallDji),
];

/// Parameters on the lattice of spacing dx with ρ0 = 1, the clamp on.
fn params(domain: Domain, dx: f64, nu: f64, dt: f64) -> WallParams {
    WallParams {
        domain,
        h: H_OVER_DX * dx,
        mass: dx * dx,
        rho0: 1.0,
        nu,
        dt,
        gravity: [0.0, 0.0],
        omega: 0.5,
        tolerance: 1e-3,
        min_iterations: 2,
        max_iterations: 100,
        warm_start: 0.5,
        boundary_pressure: BoundaryPressure::FluidPressure,
        wall_diagonal: WallDiagonal::Exact,
        free_surface: true,
    }
}

fn jitter(x: &mut [[f64; 2]], amount: f64, seed: u64) {
    let mut rng = SmallRng::seed_from_u64(seed);
    for p in x {
        p[0] += rng.random_range(-amount..amount);
        p[1] += rng.random_range(-amount..amount);
    }
}

#[test]
fn without_boundary_particles_the_periodic_reference_is_reproduced_bit_for_bit() {
    let n = 16;
    let dx = Lattice::new(n).dx;
    let rp = RefParams {
        box_size: BOX_SIZE,
        h: H_OVER_DX * dx,
        mass: dx * dx,
        rho0: 1.0,
        nu: 0.1,
        dt: 0.01,
        omega: 0.5,
        tolerance: 1e-3,
        min_iterations: 2,
        max_iterations: 100,
        warm_start: 0.5,
    };
    let wp = WallParams::periodic(&rp);
    let mut x = initial_positions(n);
    jitter(&mut x, 0.2 * dx, 3);
    let mut x: Vec<[f64; 2]> = x.iter().map(|p| wp.domain.wrap(*p)).collect();
    let mut v: Vec<[f64; 2]> = x.iter().map(|p| [(2.0 * p[0]).sin() * p[1].cos(), -(p[0] + 0.3).cos()]).collect();
    let mut p = vec![0.0; x.len()];
    let none = Boundary::empty();
    for _ in 0..3 {
        let a = substep_from(&rp, &x, &v, &p);
        let b = walls::substep(&wp, &none, &x, &v, &p);
        assert_eq!(a.rho, b.rho);
        assert_eq!(a.v_star, b.v_star);
        assert_eq!(a.s, b.s);
        assert_eq!(a.a_ii, b.a_ii);
        assert_eq!(a.p, b.p);
        assert_eq!(a.iterations, b.iterations);
        assert_eq!(a.avg_density_error.to_bits(), b.avg_density_error.to_bits());
        assert_eq!(a.x, b.x);
        assert_eq!(a.v, b.v);
        for (u, w) in a.p.iter().zip(&b.p) {
            assert_eq!(u.to_bits(), w.to_bits());
        }
        assert!(a.p.iter().any(|p| *p < 0.0), "the periodic solve keeps negative pressures");
        (x, v, p) = (b.x, b.v, b.p);
    }
}

/// A 10 × 6 fluid block on the bottom of an open tank, jittered by 0.2 dx.
fn block_on_a_wall(dx: f64) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let mut x = layout::lattice([0.0, 0.0], 10, 6, dx);
    jitter(&mut x, 0.2 * dx, 11);
    (x, layout::open_tank(10, 8, 3, dx))
}

#[test]
fn a_ii_is_the_operator_applied_to_a_unit_pressure_also_at_walls() {
    let dx = 0.1;
    let (x, x_b) = block_on_a_wall(dx);
    let domain = Domain::bounded();
    let mut p = params(domain, dx, 0.0, 0.004);
    let boundary = Boundary::resting(&domain, p.h, x_b);
    for (bp, diag) in TREATMENTS.into_iter().chain([(BoundaryPressure::Mirrored, WallDiagonal::WithWallDji)]) {
        p.boundary_pressure = bp;
        p.wall_diagonal = diag;
        let nb = Neighbors::find(&domain, p.h, &x, &boundary.x);
        let rho = passes::density(&p, &nb, &boundary);
        let sys = System::new(&p, &nb, &boundary, &rho);
        // Corner, bottom row, side, interior and top particles.
        for i in [0usize, 4, 9, 10, 25, 34, 55] {
            assert!(!nb.boundary[i].is_empty() || i == 25 || i == 34 || i == 55);
            let mut e_i = vec![0.0; x.len()];
            e_i[i] = 1.0;
            let a_p = pressure_acceleration(&p, &sys, &e_i);
            let ap = pressure_laplacian(&p, &sys, &a_p, &e_i);
            assert!(sys.a_ii[i] < 0.0);
            let rel = (ap[i] - sys.a_ii[i]).abs() / sys.a_ii[i].abs();
            assert!(rel < 1e-12, "{bp:?} {diag:?} i = {i}: (A e_i)_i = {}, a_ii = {}", ap[i], sys.a_ii[i]);
        }
    }
}

#[test]
fn akinci_volumes_and_the_density_at_a_flat_wall() {
    let (nx, dx) = (20, 0.05);
    let domain = Domain { period: [Some(nx as f64 * dx), None] };
    let h = H_OVER_DX * dx;
    // Five layers: the middle one has a full support of boundary particles.
    let wall = layout::lattice([0.0, -5.0 * dx], nx, 5, dx);
    let v = walls::boundary::akinci_volumes(&domain, h, &wall);
    for (b, x) in wall.iter().zip(&v) {
        let layer = ((-b[1] / dx) - 0.5).round() as i32;
        match layer {
            2 => assert!((x / (dx * dx) - 1.0).abs() < 1e-4, "interior V_b = {} dx²", x / (dx * dx)),
            0 | 4 => assert!(*x > 1.2 * dx * dx, "surface layers sample half a support: {}", x / (dx * dx)),
            _ => {}
        }
    }
    // Three layers with fluid resting on them: the density of the first fluid row.
    let wall = layout::lattice([0.0, -3.0 * dx], nx, 3, dx);
    let fluid = layout::lattice([0.0, 0.0], nx, 6, dx);
    let p = params(domain, dx, 0.0, 0.001);
    let boundary = Boundary::resting(&domain, h, wall);
    let nb = Neighbors::find(&domain, h, &fluid, &boundary.x);
    let rho = passes::density(&p, &nb, &boundary);
    let interior = rho[2 * nx..3 * nx].iter().sum::<f64>() / nx as f64;
    let first = rho[..nx].iter().sum::<f64>() / nx as f64;
    let second = rho[nx..2 * nx].iter().sum::<f64>() / nx as f64;
    println!("flat wall: rho first row {first:.6}, second {second:.6}, third {interior:.6} (rho0 = 1)");
    println!(
        "V_b of the 3 layers (top first), in dx²: {:?}",
        [0, nx, 2 * nx].map(|k| boundary.volume[2 * nx - k] / (dx * dx))
    );
    assert!((interior - 1.0).abs() < 1e-4);
    // The Akinci volume of the top layer (1.31 dx²) over-weights it: measured 1.0706 ρ0
    // in the first fluid row, 1.0029 ρ0 in the second.
    assert!((first - 1.0706).abs() < 1e-3 && (second - 1.0029).abs() < 1e-3, "{first} {second}");
    // With the lattice volume dx² the layers continue the fluid's lattice: ρ = ρ0.
    let lattice = Boundary::with_volume(boundary.x.clone(), boundary.v.clone(), dx * dx);
    let rho = passes::density(&p, &nb, &lattice);
    assert!(rho[..3 * nx].iter().all(|r| (r - 1.0).abs() < 1e-4), "{:?}", &rho[..3 * nx]);
}

#[test]
fn a_wall_moving_into_the_fluid_compresses_it_in_the_source_term() {
    let (nx, dx) = (12, 0.1);
    let domain = Domain { period: [Some(nx as f64 * dx), None] };
    let p = params(domain, dx, 0.0, 0.01);
    let fluid = layout::lattice([0.0, 0.0], nx, 4, dx);
    let wall = layout::lattice([0.0, -3.0 * dx], nx, 3, dx);
    let v = vec![[0.0, 0.0]; fluid.len()];
    let resting = Boundary::resting(&domain, p.h, wall.clone());
    let rising = Boundary::new(&domain, p.h, wall.clone(), vec![[0.0, 1.0]; wall.len()]);
    assert_eq!(resting.volume, rising.volume);
    let a = walls::substep(&p, &resting, &fluid, &v, &vec![0.0; fluid.len()]);
    let b = walls::substep(&p, &rising, &fluid, &v, &vec![0.0; fluid.len()]);
    for i in 0..nx {
        assert!(b.s[i] < a.s[i] - 0.02, "i = {i}: s {} (rising) vs {} (resting)", b.s[i], a.s[i]);
        assert!(b.v[i][1] > 0.1, "the bottom row is pushed up: {:?}", b.v[i]);
    }
}

#[test]
fn a_moving_lid_drives_the_flow() {
    // Periodic channel 16 × 10, resting bottom wall and a lid moving at U = 1 along x.
    let (nx, ny, dx, u) = (16, 10, 0.1, 1.0);
    let domain = Domain { period: [Some(nx as f64 * dx), None] };
    let mut p = params(domain, dx, 0.1, 0.01);
    p.free_surface = false;
    let bottom = layout::lattice([0.0, -3.0 * dx], nx, 3, dx);
    let lid = layout::lattice([0.0, ny as f64 * dx], nx, 3, dx);
    let mut v_b = vec![[0.0, 0.0]; bottom.len()];
    v_b.extend(vec![[u, 0.0]; lid.len()]);
    // Lattice volumes: with Akinci's the walls over-weight the fluid rows next to them by
    // 7 %, which a closed channel cannot relax.
    let boundary = Boundary::with_volume([bottom, lid].concat(), v_b, dx * dx);
    let mut x = layout::lattice([0.0, 0.0], nx, ny, dx);
    let mut v = vec![[0.0, 0.0]; x.len()];
    let mut pr = vec![0.0; x.len()];
    for _ in 0..50 {
        let step = walls::substep(&p, &boundary, &x, &v, &pr);
        (x, v, pr) = (step.x, step.v, step.p);
    }
    let row_mean = |lo: f64, hi: f64| {
        let sel: Vec<[f64; 2]> = x.iter().zip(&v).filter(|(x, _)| (lo..hi).contains(&x[1])).map(|(_, v)| *v).collect();
        [sel.iter().map(|v| v[0]).sum::<f64>() / sel.len() as f64, sel.iter().map(|v| v[1].abs()).fold(0.0, f64::max)]
    };
    let top = row_mean((ny - 2) as f64 * dx, ny as f64 * dx);
    let bottom = row_mean(0.0, 2.0 * dx);
    println!("lid: mean v_x near the lid {:.4}, near the bottom {:.4} (U = {u})", top[0], bottom[0]);
    assert!(top[0] > 0.2 * u && top[0] < u, "{top:?}");
    assert!(bottom[0] >= 0.0 && bottom[0] < 0.5 * top[0], "{bottom:?}");
    assert!(top[1] < 0.1 * u && bottom[1] < 0.1 * u, "{top:?} {bottom:?}");
}

/// The hydrostatic tank: n × n fluid particles of spacing dx = 1/n (H = W = 1) in an open
/// tank of 3 wall layers, g = 1 ramped on over t_ramp = 1 as PySPH's
/// `examples/hydrostatic_tank.py` (0.5 (sin((t/t_ramp − ½)π) + 1)), ν = √(gH) H / 100.
struct Tank {
    params: WallParams,
    boundary: Boundary,
    x: Vec<[f64; 2]>,
    v: Vec<[f64; 2]>,
    p: Vec<f64>,
    t: f64,
}

const G: f64 = 1.0;
const T_RAMP: f64 = 1.0;

impl Tank {
    fn new(n: usize, bp: BoundaryPressure, diag: WallDiagonal, akinci: bool) -> Self {
        let dx = 1.0 / n as f64;
        let domain = Domain::bounded();
        let mut params = params(domain, dx, (G * 1.0f64).sqrt() / 100.0, 0.005);
        params.boundary_pressure = bp;
        params.wall_diagonal = diag;
        // Gravity compresses only the particles at the bottom within one substep; the
        // hydrostatic field must come from a converged global solve, not from density
        // drift, hence a tight tolerance, a full warm start and many iterations.
        params.tolerance = 1e-6;
        params.warm_start = 1.0;
        params.max_iterations = 1000;
        let x_b = layout::open_tank(n, 3 * n / 2, 3, dx);
        let boundary = if akinci {
            Boundary::resting(&domain, params.h, x_b)
        } else {
            let v_b = vec![[0.0, 0.0]; x_b.len()];
            Boundary::with_volume(x_b, v_b, dx * dx)
        };
        let x = layout::lattice([0.0, 0.0], n, n, dx);
        let (v, p) = (vec![[0.0, 0.0]; x.len()], vec![0.0; x.len()]);
        Tank { params, boundary, x, v, p, t: 0.0 }
    }

    fn step(&mut self) -> WallStep {
        let ramp =
            if self.t < T_RAMP { 0.5 * (((self.t / T_RAMP) - 0.5) * std::f64::consts::PI).sin() + 0.5 } else { 1.0 };
        self.params.gravity = [0.0, -G * ramp];
        let step = walls::substep(&self.params, &self.boundary, &self.x, &self.v, &self.p);
        self.x.clone_from(&step.x);
        self.v.clone_from(&step.v);
        self.p.clone_from(&step.p);
        self.t += self.params.dt;
        step
    }

    /// Relative L2 error of p against ρ0 g (H − y), H = 1.
    fn pressure_rel_l2(&self) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for (x, p) in self.x.iter().zip(&self.p) {
            let p_ref = self.params.rho0 * G * (1.0 - x[1]);
            num += (p - p_ref) * (p - p_ref);
            den += p_ref * p_ref;
        }
        (num / den).sqrt()
    }

    fn max_speed(&self) -> f64 {
        self.v.iter().map(|v| (v[0] * v[0] + v[1] * v[1]).sqrt()).fold(0.0, f64::max)
    }

    /// Fluid particles beyond a wall surface (y < 0, x < 0 or x > W), and beyond the
    /// centre line of a wall's first layer (half a spacing further).
    fn penetrations(&self) -> (usize, usize) {
        let beyond = |d: f64| self.x.iter().filter(|x| x[1] < -d || x[0] < -d || x[0] > 1.0 + d).count();
        let dx = self.params.mass.sqrt();
        (beyond(0.0), beyond(0.5 * dx))
    }
}

struct TankResult {
    rel_l2: f64,
    speed: f64,
    penetrations: usize,
    deep: usize,
    clamped: usize,
    negative: usize,
    iterations: f64,
}

fn run_tank(bp: BoundaryPressure, diag: WallDiagonal, akinci: bool, substeps: usize) -> TankResult {
    let mut tank = Tank::new(20, bp, diag, akinci);
    let (mut penetrations, mut deep, mut negative, mut iterations) = (0, 0, 0, 0u64);
    let mut clamped = 0;
    for _ in 0..substeps {
        let step = tank.step();
        let (beyond, far) = tank.penetrations();
        penetrations = penetrations.max(beyond);
        deep = deep.max(far);
        negative += step.p.iter().filter(|p| **p < 0.0).count();
        clamped = step.p.iter().filter(|p| **p == 0.0).count();
        iterations += step.iterations as u64;
    }
    let r = TankResult {
        rel_l2: tank.pressure_rel_l2(),
        speed: tank.max_speed() / (G * 1.0f64).sqrt(),
        penetrations,
        deep,
        clamped,
        negative,
        iterations: iterations as f64 / substeps as f64,
    };
    println!(
        "hydrostatic 20x20, {bp:?}/{diag:?}, {} volumes, t = {:.2}: pressure_rel_l2 {:.4}, max |v|/sqrt(gH) {:.2e}, \
         beyond the wall surface {} (beyond its first layer {}), p = 0 at the end {}, negative p {}, mean iterations {:.1}",
        if akinci { "Akinci" } else { "lattice" },
        tank.t,
        r.rel_l2,
        r.speed,
        r.penetrations,
        r.deep,
        r.clamped,
        r.negative,
        r.iterations
    );
    r
}

fn check_tank(r: &TankResult, rel_l2: f64) {
    assert_eq!(r.deep, 0, "a particle passed the first wall layer");
    assert_eq!(r.negative, 0);
    assert!(r.speed < 0.1, "not at rest: max |v|/sqrt(gH) = {}", r.speed);
    assert!(r.rel_l2 < rel_l2, "pressure_rel_l2 {}", r.rel_l2);
}

// Measured (lattice volumes, t = 5, 1000 substeps): FluidPressure 0.569 (max |v| 0.017
// sqrt(gH), none beyond the wall surface), Mirrored 0.349 (0.042 sqrt(gH), 2 beyond the
// wall surface, none beyond its first layer), FluidPressure/WithWallDji 0.605.
#[test]
fn hydrostatic_tank_fluid_pressure() {
    let r = run_tank(BoundaryPressure::FluidPressure, WallDiagonal::Exact, false, 1000);
    check_tank(&r, 0.8);
    assert_eq!(r.penetrations, 0);
}

#[test]
fn hydrostatic_tank_mirrored() {
    let r = run_tank(BoundaryPressure::Mirrored, WallDiagonal::Exact, false, 1000);
    check_tank(&r, 0.5);
}

/// All treatments, also on Akinci volumes, for the record (slow: ~1 min):
/// `cargo test --release --test reference_walls -- --ignored --nocapture`.
#[test]
#[ignore]
fn hydrostatic_tank_all_treatments_and_volumes() {
    for akinci in [false, true] {
        for (bp, diag) in TREATMENTS {
            run_tank(bp, diag, akinci, 1000);
        }
    }
}

#[test]
fn the_clamp_keeps_p_non_negative_and_zero_at_the_surface() {
    let mut tank = Tank::new(12, BoundaryPressure::FluidPressure, WallDiagonal::Exact, false);
    tank.t = T_RAMP;
    let mut step = tank.step();
    for _ in 0..20 {
        step = tank.step();
        assert!(step.p.iter().all(|p| *p >= 0.0));
    }
    let n = 12;
    let top = &step.p[n * (n - 1)..];
    assert!(top.iter().filter(|p| **p == 0.0).count() >= n / 2, "top row p = {top:?}");
    assert!(step.p[..n].iter().all(|p| *p > 0.0), "bottom row p = {:?}", &step.p[..n]);
    // Without neighbours: p = 0 and a free flight.
    let p = params(Domain::bounded(), 0.1, 0.1, 0.01);
    let lone = walls::substep(&p, &Boundary::empty(), &[[0.5, 0.5]], &[[1.0, 0.0]], &[3.0]);
    assert_eq!(lone.p, vec![0.0]);
    assert!((lone.x[0][0] - 0.51).abs() < 1e-15);
}
