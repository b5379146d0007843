// neighbors.wgsl — neighbour search (after common.wgsl; see src/sim/neighbors.rs): a key
// per particle (dense-grid cell index or compact-hash slot, `cell_key` in common.wgsl),
// the [start, end) table of every key over the sorted (key, index) pairs, and the
// reordering of the particle data (x, v, id, p) into sorted order.

@group(0) @binding(1) var<storage, read_write> pairs: array<vec2<u32>>;      // (key, particle index)
@group(0) @binding(2) var<storage, read_write> cell_range: array<vec2<u32>>; // [start, end) per key
@group(0) @binding(3) var<storage, read_write> pos_src: array<vecf>;
@group(0) @binding(4) var<storage, read_write> vel_src: array<vecf>;
@group(0) @binding(5) var<storage, read_write> id_src: array<u32>;
@group(0) @binding(6) var<storage, read_write> pos: array<vecf>;
@group(0) @binding(7) var<storage, read_write> vel: array<vecf>;
@group(0) @binding(8) var<storage, read_write> id: array<u32>;
@group(0) @binding(9) var<storage, read_write> p_src: array<f32>;
@group(0) @binding(10) var<storage, read_write> p: array<f32>;
// (x, v) of the sorted set, for the neighbour loops (src/sim/mirror.rs).
@group(0) @binding(11) var xv_out: texture_storage_2d<rgba32float, write>;

// (key, i) for particle i, into the sort's input. The bitonic sort's padding beyond n
// (u32::MAX pairs, which sort last and so stay in place) was written once at creation.
fn write_key(i: u32) {
    if (i < params.n) {
        pairs[i] = vec2<u32>(cell_key(cell_of(pos_src[i])), i);
    }
}

@compute @workgroup_size(WG)
fn cell_keys(@builtin(global_invocation_id) gid: vec3<u32>) {
    write_key(gid.x);
}

// The keys and the emptied table, in one dispatch over max(n, table entries) (the two are
// independent): for `run_ranges`, which writes the non-empty runs only.
@compute @workgroup_size(WG)
fn cell_keys_clearing(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x < table_len()) {
        cell_range[gid.x] = vec2<u32>(0u, 0u);
    }
    write_key(gid.x);
}

// The first sorted place whose key is ≥ k (n if none): at most ⌈log₂(n + 1)⌉ steps.
fn lower_bound(k: u32) -> u32 {
    var lo = 0u;
    var hi = params.n;
    while (lo < hi) {
        let mid = (lo + hi) / 2u;
        if (pairs[mid].x < k) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return lo;
}

// The grid's table: [start, end) of every key's run in the sorted pairs, one invocation
// per key, an empty key's run empty at the place it would be, so that a query can take a
// row's three cells, consecutive keys, as one range (query.wgsl). Invocation k writes the
// start of k and the end of k − 1; every entry is written, so the table needs no clearing.
@compute @workgroup_size(WG)
fn cell_ranges(@builtin(global_invocation_id) gid: vec3<u32>) {
    let k = gid.x;
    let len = table_len();
    if (k >= len) {
        return;
    }
    let start = lower_bound(k);
    cell_range[k].x = start;
    if (k > 0u) {
        cell_range[k - 1u].y = start;
    }
    if (k == len - 1u) {
        cell_range[k].y = params.n;
    }
}

// The hash's table (its query visits slots one by one, so empty slots need only be
// empty): each run of equal keys in the sorted pairs writes its own start and end, into
// the table `cell_keys_clearing` emptied — one invocation per pair instead of a binary
// search for each of the m + 1 slots.
@compute @workgroup_size(WG)
fn run_ranges(@builtin(global_invocation_id) gid: vec3<u32>) {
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
    let x = pos_src[j];
    let v = vel_src[j];
    pos[s] = x;
    vel[s] = v;
    id[s] = id_src[j];
    textureStore(xv_out, pair_texel(s, 0u), pair_lo(x, v));
    if (PAIR_TEXELS > 1u) {
        textureStore(xv_out, pair_texel(s, 1u), pair_hi(x, v));
    }
}

// The pressure's gather, like `reorder` (its own entry point: WebGPU allows 8 storage
// buffers per stage). The final pressure of the last substep moves with its particle so
// that the next substep can start its Jacobi loop from it (warm start; from p⁰ = 0 the
// host skips it: `predict` sets p⁰ without reading it).
@compute @workgroup_size(WG)
fn reorder_pressure(@builtin(global_invocation_id) gid: vec3<u32>) {
    let s = gid.x;
    if (s >= params.n) {
        return;
    }
    let j = pairs[s].y;
    p[s] = p_src[j];
    let off = p_div_offset();
    if (arrayLength(&p) >= off + params.n) {
        p[off + s] = p_src[off + j]; // DFSPH's divergence pressure
    }
}
