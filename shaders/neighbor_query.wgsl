// neighbor_query.wgsl — writes each particle's neighbour list using exactly the query of
// the solver's density pass (query.wgsl's runs and images, r < support), for tests and
// diagnostics; and a bare query pass for benchmarks. Both run on the positions the
// search was built from.

@group(0) @binding(1) var<storage, read_write> pos: array<vecf>;
@group(0) @binding(2) var<storage, read_write> cell_range: array<vec2<u32>>;
@group(0) @binding(3) var<storage, read_write> id: array<u32>;
@group(0) @binding(4) var<storage, read_write> lists: array<u32>; // per particle: count, then ids
@group(0) @binding(5) var<uniform> capacity: vec4<u32>;            // x: ids per list

@compute @workgroup_size(WG)
fn neighbour_lists(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let stride = capacity.x + 1u;
    let xi = pos[i];
    let c = cell_of(xi);
    let slots = query_slots(c);
    let h2 = params.support * params.support;
    var count = 0u;
    for (var r = 0u; r < query_runs(); r++) {
        var run = query_run(c, slots, r);
        while (run.left > 0u) {
            let j = run.j;
            let xij = run_image(run, xi - pos[j]);
            if (dot(xij, xij) < h2) {
                if (count < capacity.x) {
                    lists[id[i] * stride + 1u + count] = id[j];
                }
                count++;
            }
            run_next(&run);
        }
    }
    lists[id[i] * stride] = count;
}

@group(0) @binding(6) var<storage, read_write> sums: array<f32>;
// (x, v) of the set the search sorted, as the solver's neighbour loops read it
// (src/sim/mirror.rs; written by the search's reorder).
@group(0) @binding(7) var xv_tex: texture_2d<f32>;

// One solver-like query pass for benchmarks: Σ_j W(r_ij) over the neighbours of each
// particle (the density loop of iisph.wgsl without the mass: x_j from the texture mirror),
// written per sorted slot.
@compute @workgroup_size(WG)
fn kernel_sum(@builtin(global_invocation_id) gid: vec3<u32>) {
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
            let xij = run_image(run, xi - load_pair_a(xv_tex, j));
            let r2 = dot(xij, xij);
            if (r2 < h2) {
                sum += kernel_w(sqrt(r2));
            }
            run_next(&run);
        }
    }
    sums[i] = sum;
}
