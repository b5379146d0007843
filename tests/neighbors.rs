//! The neighbour search of a `Simulation` (keys, sort, cell ranges, reorder, 3×3-cell
//! query) against a brute-force O(N²) search with periodic minimum-image distances, for
//! every search (dense grid, compact hash) × sort (bitonic, radix, counting). tests/search.rs holds
//! the standalone cases (any N, tiny hash tables, unbounded coordinates) and the sorts.
mod common;

use iisph::config::{SimConfig, SimInput};
use iisph::reference::neighbors::brute_force;
use iisph::sim::neighbors::NeighborMethod;
use iisph::sim::query::neighbour_lists;
use iisph::sim::sort::SortMethod;
use iisph::sim::Simulation;
use rand::{Rng, SeedableRng};

/// Pairs whose distance is within this of the support radius may fall either side in f32
/// (positions ≈ 6 carry ±5e-7 absolute error); they are not counted as mismatches.
const AMBIGUOUS: f64 = 1e-5;

fn check(particles: u32, x: Vec<[f32; 2]>) {
    for neighbors in NeighborMethod::ALL {
        for sort in SortMethod::ALL {
            check_with(particles, &x, neighbors, sort);
        }
    }
}

fn check_with(particles: u32, x: &[[f32; 2]], neighbors: NeighborMethod, sort: SortMethod) {
    let cfg = SimConfig::new(&SimInput { particles, neighbors, sort, ..Default::default() }).unwrap();
    assert_eq!(x.len(), cfg.count as usize);
    let v = vec![[0.0f32; 2]; x.len()];
    let gpu = &common::gpu();
    let mut sim = Simulation::new(gpu, &cfg, x, &v);
    let got = neighbour_lists(gpu, &mut sim, 512);
    let x64: Vec<[f64; 2]> = x.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
    let want = brute_force(&x64, cfg.periodic_box(), cfg.h);
    let mut compared = 0usize;
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        let w_ids: Vec<u32> = w.iter().map(|n| n.j as u32).collect();
        for &j in g.iter().filter(|j| !w_ids.contains(j)).chain(w_ids.iter().filter(|j| !g.contains(j))) {
            let d = [
                iisph::reference::min_image(x64[i][0] - x64[j as usize][0], cfg.periodic_box()),
                iisph::reference::min_image(x64[i][1] - x64[j as usize][1], cfg.periodic_box()),
            ];
            let r = d[0].hypot(d[1]);
            assert!(
                (r - cfg.support).abs() < AMBIGUOUS,
                "{neighbors:?} + {sort:?}: particle {i} at {:?}: neighbour {j} at r = {r} (support {}) found by only one search\nGPU {g:?}\nbrute force {w_ids:?}",
                x[i],
                cfg.support
            );
        }
        compared += w_ids.len();
    }
    assert!(compared > x.len(), "every particle has at least itself as neighbour");
}

#[test]
fn random_periodic_particles_match_brute_force() {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(7);
    let l = std::f32::consts::TAU;
    let x: Vec<[f32; 2]> = (0..1024).map(|_| [rng.random_range(0.0..l), rng.random_range(0.0..l)]).collect();
    check(1024, x);
}

#[test]
fn particles_on_cell_borders_and_box_edges_match_brute_force() {
    let cfg = SimConfig::new(&SimInput { particles: 400, ..Default::default() }).unwrap();
    let l = cfg.periodic_box() as f32;
    let c = cfg.cell_size as f32;
    let below_l = f32::from_bits(l.to_bits() - 1);
    let mut x: Vec<[f32; 2]> = Vec::new();
    // Exactly on cell borders (both axes), on the box edges 0 and just below L.
    for k in 0..cfg.grid[0] {
        x.push([k as f32 * c, 0.0]);
        x.push([0.0, k as f32 * c]);
        x.push([k as f32 * c, below_l]);
        x.push([below_l, k as f32 * c + 0.5 * c]);
    }
    x.push([0.0, 0.0]);
    x.push([below_l, below_l]);
    x.push([below_l, 0.0]);
    x.push([0.0, below_l]);
    let mut rng = rand::rngs::SmallRng::seed_from_u64(11);
    while x.len() < 400 {
        // Near borders: a cell corner plus a tiny offset either way, wrapped.
        let kx = rng.random_range(0..cfg.grid[0]) as f32 * c;
        let ky = rng.random_range(0..cfg.grid[0]) as f32 * c;
        let e: f32 = rng.random_range(-1e-4..1e-4);
        x.push([(kx + e).rem_euclid(l).min(below_l), (ky - e).rem_euclid(l).min(below_l)]);
    }
    x.truncate(400);
    check(400, x);
}

#[test]
fn clustered_particles_in_few_cells_match_brute_force() {
    // Dense clumps: many particles per cell, most cells empty.
    let mut rng = rand::rngs::SmallRng::seed_from_u64(3);
    let x: Vec<[f32; 2]> = (0..400)
        .map(|k| {
            let centre = if k % 2 == 0 { [1.0f32, 1.0] } else { [6.1f32, 3.0] };
            [
                (centre[0] + rng.random_range(-0.3f32..0.3)).rem_euclid(std::f32::consts::TAU),
                (centre[1] + rng.random_range(-0.3f32..0.3)).rem_euclid(std::f32::consts::TAU),
            ]
        })
        .collect();
    check(400, x);
}
