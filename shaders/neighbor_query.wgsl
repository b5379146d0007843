// neighbor_query.wgsl — writes each particle's neighbour list using exactly the query of
// the solver passes (3×3 cells, minimum image, r < support), for tests and diagnostics.

@group(0) @binding(1) var<storage, read_write> pos: array<vec2<f32>>;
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
    let cells = neighbour_cells(cell_of(xi));
    let h2 = params.support * params.support;
    var count = 0u;
    for (var c = 0u; c < 9u; c++) {
        let range = cell_range[cells[c]];
        for (var j = range.x; j < range.y; j++) {
            let xij = min_image(xi - pos[j]);
            if (dot(xij, xij) < h2) {
                if (count < capacity.x) {
                    lists[id[i] * stride + 1u + count] = id[j];
                }
                count++;
            }
        }
    }
    lists[id[i] * stride] = count;
}

@group(0) @binding(6) var<storage, read_write> sums: array<f32>;

// One solver-like query pass for benchmarks: Σ_j W(r_ij) over the neighbours of each
// particle (the density loop of iisph.wgsl without the mass), written per sorted slot.
@compute @workgroup_size(WG)
fn kernel_sum(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let xi = pos[i];
    let cells = neighbour_cells(cell_of(xi));
    let h2 = params.support * params.support;
    var sum = 0.0;
    for (var c = 0u; c < 9u; c++) {
        let range = cell_range[cells[c]];
        for (var j = range.x; j < range.y; j++) {
            let xij = min_image(xi - pos[j]);
            let r2 = dot(xij, xij);
            if (r2 < h2) {
                sum += kernel_w(sqrt(r2));
            }
        }
    }
    sums[i] = sum;
}
