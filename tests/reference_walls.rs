//! The CPU f64 wall reference (src/reference/walls): its periodic special case against the
//! periodic reference, the exactness of a_ii with boundary neighbours, Akinci volumes,
//! moving walls (the hydrostatic tank and the free-surface clamp are in
//! tests/hydrostatic_tank.rs; `cargo test --release --test reference_walls --
//! --nocapture` prints the measured numbers).

use iisph::kernel::H_OVER_DX;
use iisph::reference::walls::pairs::Neighbors;
use iisph::reference::walls::solve::{pressure_acceleration, pressure_laplacian, System};
use iisph::reference::walls::{self, layout, passes, Boundary, BoundaryPressure, Domain, WallDiagonal, WallParams};
use iisph::reference::{substep_from, RefParams};
use iisph::scene::taylor_green::{initial_positions, Lattice};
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
        viscous_correction: 0.0,
        dt,
        summation_prediction: false,
        gravity: [0.0, 0.0],
        omega: 0.5,
        tolerance: 1e-3,
        relative_tolerance: 1.0,
        min_iterations: 2,
        max_iterations: 100,
        warm_start: 0.5,
        boundary_pressure: BoundaryPressure::FluidPressure,
        wall_diagonal: WallDiagonal::Exact,
        free_surface: true,
        pressure_scale: 1.0,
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
    let rp = RefParams::taylor_green_lattice(n);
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

#[test]
fn extrapolated_boundary_pressures_continue_a_hydrostatic_field() {
    // Adami et al. 2012 Eq. 27 is exact for p = ρ0 g (H − y) and ρ_f = ρ0: each fluid
    // neighbour's p_f + ρ0 g (y_f − y_b) is p at the boundary particle.
    let (nx, dx, g, top) = (12, 0.1, 2.0, 0.8);
    let domain = Domain { period: [Some(nx as f64 * dx), None] };
    let mut p = params(domain, dx, 0.0, 0.01);
    p.gravity = [0.0, -g];
    p.boundary_pressure = BoundaryPressure::Extrapolated;
    let fluid = layout::lattice([0.0, 0.0], nx, 8, dx);
    let boundary =
        Boundary::with_volume(layout::lattice([0.0, -3.0 * dx], nx, 3, dx), vec![[0.0, 0.0]; 3 * nx], dx * dx);
    let nb = Neighbors::find(&domain, p.h, &fluid, &boundary.x);
    let rho = vec![1.0; fluid.len()];
    let sys = System::new(&p, &nb, &boundary, &rho);
    let pf: Vec<f64> = fluid.iter().map(|x| g * (top - x[1])).collect();
    let p_b = sys.boundary_pressures(&pf);
    for (x_b, p_b) in boundary.x.iter().zip(&p_b) {
        if x_b[1] > -2.0 * dx {
            assert!((p_b - g * (top - x_b[1])).abs() < 1e-12, "y_b = {}: p_b = {p_b}", x_b[1]);
        } else {
            assert_eq!(*p_b, 0.0, "no fluid neighbours");
        }
    }
}
