// counting.wgsl — counting sort of (key, index) pairs by key (after common.wgsl; see
// src/sim/counting.rs), for keys below a bound K of the order of n (cell indices, hash
// slots): count each key (atomics), prefix-sum the counts (blocks of keys, then the
// block sums in one invocation), scatter each pair into its key's run (atomics: in any
// order within the run), then place each pair at its run's start plus the number of the
// run's pairs with a smaller index — the (key, index) order of the other sorts,
// deterministic. The prefix sums give a table of every key's run [start, end) (an empty
// key's run empty where it would be), which the placement reads; in the neighbour search
// it is the search's own table, which then needs no pass of its own. No workgroup
// barriers (on lavapipe a barrier runs the shader as one fibre per SIMD slice), and no
// invocation loops over more than one run or block.

struct Sizes {
    n: u32,      // pairs
    keys: u32,   // K, the key bound
    blocks: u32, // ⌈K / block⌉
    block: u32,  // keys per block of the prefix sum: blocks ≤ 32 768
}

@group(0) @binding(1) var<storage, read_write> src: array<vec2<u32>>;       // (key, index), unsorted
@group(0) @binding(2) var<storage, read_write> dst: array<vec2<u32>>;       // sorted
@group(0) @binding(3) var<storage, read_write> count: array<atomic<u32>>;   // per key; 0 between sorts
@group(0) @binding(4) var<storage, read_write> cursor: array<atomic<u32>>;  // per key: next free place
@group(0) @binding(5) var<storage, read_write> block_sum: array<u32>;       // per block of keys
@group(0) @binding(6) var<uniform> sizes: Sizes;
@group(0) @binding(7) var<storage, read_write> table: array<vec2<u32>>;     // per key: its run's [start, end)
@group(0) @binding(8) var<storage, read_write> scattered: array<vec2<u32>>; // grouped by key

@compute @workgroup_size(WG)
fn count_keys(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i < sizes.n) {
        atomicAdd(&count[src[i].x], 1u);
    }
}

// block_sum[b] = Σ count over keys [b·block, (b + 1)·block).
@compute @workgroup_size(WG)
fn sum_blocks(@builtin(global_invocation_id) gid: vec3<u32>) {
    let b = gid.x;
    if (b >= sizes.blocks) {
        return;
    }
    let end = min((b + 1u) * sizes.block, sizes.keys);
    var s = 0u;
    for (var k = b * sizes.block; k < end; k++) {
        s += atomicLoad(&count[k]);
    }
    block_sum[b] = s;
}

// block_sum → its exclusive prefix sum, in one invocation (at most 32 768 entries,
// within llvmpipe's loop limit).
@compute @workgroup_size(1)
fn scan_blocks() {
    var s = 0u;
    for (var b = 0u; b < sizes.blocks; b++) {
        let c = block_sum[b];
        block_sum[b] = s;
        s += c;
    }
}

// table[k] = key k's run [start, end), cursor[k] = its start; the counts are reset for
// the next sort.
@compute @workgroup_size(WG)
fn run_starts(@builtin(global_invocation_id) gid: vec3<u32>) {
    let b = gid.x;
    if (b >= sizes.blocks) {
        return;
    }
    let end = min((b + 1u) * sizes.block, sizes.keys);
    var s = block_sum[b];
    for (var k = b * sizes.block; k < end; k++) {
        let c = atomicExchange(&count[k], 0u);
        table[k] = vec2<u32>(s, s + c);
        atomicStore(&cursor[k], s);
        s += c;
    }
}

// Each pair into the next free place of its key's run.
@compute @workgroup_size(WG)
fn scatter(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= sizes.n) {
        return;
    }
    let pair = src[i];
    scattered[atomicAdd(&cursor[pair.x], 1u)] = pair;
}

// The pair at place s of its run goes to the run's start plus the number of the run's
// pairs with a smaller index (indices are distinct): one pass over its own run.
@compute @workgroup_size(WG)
fn rank_runs(@builtin(global_invocation_id) gid: vec3<u32>) {
    let s = gid.x;
    if (s >= sizes.n) {
        return;
    }
    let pair = scattered[s];
    let run = table[pair.x];
    var rank = 0u;
    for (var t = run.x; t < run.y; t++) {
        rank += u32(scattered[t].y < pair.y);
    }
    dst[run.x + rank] = pair;
}
