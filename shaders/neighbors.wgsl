// neighbors.wgsl — uniform-grid neighbour search (after common.wgsl): a cell key per
// particle, the cell start/end table over the sorted (cell, index) pairs, and the
// reordering of particle data into sorted order for locality.

@group(0) @binding(1) var<storage, read_write> pairs: array<vec2<u32>>;      // (cell, particle index)
@group(0) @binding(2) var<storage, read_write> cell_range: array<vec2<u32>>; // [start, end) per cell
@group(0) @binding(3) var<storage, read_write> pos_src: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read_write> vel_src: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read_write> id_src: array<u32>;
@group(0) @binding(6) var<storage, read_write> pos: array<vec2<f32>>;
@group(0) @binding(7) var<storage, read_write> vel: array<vec2<f32>>;
@group(0) @binding(8) var<storage, read_write> id: array<u32>;

// One pair per sort slot; the padding sorts last.
@compute @workgroup_size(WG)
fn cell_keys(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n_padded) {
        return;
    }
    if (i < params.n) {
        pairs[i] = vec2<u32>(cell_index(cell_of(pos_src[i])), i);
    } else {
        pairs[i] = vec2<u32>(0xffffffffu, 0xffffffffu);
    }
}

@compute @workgroup_size(WG)
fn clear_ranges(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x < params.grid_n * params.grid_n) {
        cell_range[gid.x] = vec2<u32>(0u, 0u);
    }
}

// Each run of equal cells in the sorted pairs writes its own start and end.
@compute @workgroup_size(WG)
fn cell_ranges(@builtin(global_invocation_id) gid: vec3<u32>) {
    let s = gid.x;
    if (s >= params.n) {
        return;
    }
    let key = pairs[s].x;
    if (s == 0u || pairs[s - 1u].x != key) {
        cell_range[key].x = s;
    }
    if (s == params.n - 1u || pairs[s + 1u].x != key) {
        cell_range[key].y = s + 1u;
    }
}

// Gathers the particle data into sorted order (src set → current set).
@compute @workgroup_size(WG)
fn reorder(@builtin(global_invocation_id) gid: vec3<u32>) {
    let s = gid.x;
    if (s >= params.n) {
        return;
    }
    let j = pairs[s].y;
    pos[s] = pos_src[j];
    vel[s] = vel_src[j];
    id[s] = id_src[j];
}
