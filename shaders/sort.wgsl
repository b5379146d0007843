// sort.wgsl — bitonic sort (Batcher 1968; paper §7.3, Algorithm 2) of (key, index)
// pairs, ascending in (key, index) so ties break by particle index (deterministic).
// Blocks of 512 pairs are sorted in workgroup memory; strides ≥ 512 run as global passes,
// shorter strides of each merge as one workgroup pass.

struct Stage {
    k: u32, // size of the bitonic sequences being merged
    j: u32, // compare distance
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(1) var<storage, read_write> pairs: array<vec2<u32>>;
@group(0) @binding(2) var<uniform> stage: Stage;

const BLOCK: u32 = 512u;
var<workgroup> block: array<vec2<u32>, 512>;

fn pair_less(a: vec2<u32>, b: vec2<u32>) -> bool {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
}

// Thread t of a stride-j step handles the pair (i, i + j), i with bit j clear; the
// direction is ascending when bit k of the global index is clear.
fn pair_of(t: u32, j: u32) -> u32 {
    return (t / j) * 2u * j + (t % j);
}

fn compare_in_block(t: u32, base: u32, k: u32, j: u32) {
    let i = pair_of(t, j);
    let l = i + j;
    let ascending = ((base + i) & k) == 0u;
    let a = block[i];
    let b = block[l];
    if (pair_less(b, a) == ascending) {
        block[i] = b;
        block[l] = a;
    }
}

fn load_block(base: u32, t: u32) {
    block[t] = pairs[base + t];
    block[t + WG] = pairs[base + t + WG];
    workgroupBarrier();
}

fn store_block(base: u32, t: u32) {
    workgroupBarrier();
    pairs[base + t] = block[t];
    pairs[base + t + WG] = block[t + WG];
}

// All stages k = 2 … 512 inside each block.
@compute @workgroup_size(WG)
fn sort_block(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let base = wid.x * BLOCK;
    if (base >= params.n_padded) {
        return;
    }
    load_block(base, lid.x);
    for (var k = 2u; k <= BLOCK; k <<= 1u) {
        for (var j = k >> 1u; j > 0u; j >>= 1u) {
            compare_in_block(lid.x, base, k, j);
            workgroupBarrier();
        }
    }
    store_block(base, lid.x);
}

// One stride j ≥ 512 of merge stage k, over the whole array.
@compute @workgroup_size(WG)
fn merge_global(@builtin(global_invocation_id) gid: vec3<u32>) {
    let t = gid.x;
    if (t >= params.n_padded / 2u) {
        return;
    }
    let i = pair_of(t, stage.j);
    let l = i + stage.j;
    let ascending = (i & stage.k) == 0u;
    let a = pairs[i];
    let b = pairs[l];
    if (pair_less(b, a) == ascending) {
        pairs[i] = b;
        pairs[l] = a;
    }
}

// Strides 256 … 1 of merge stage k, inside each block.
@compute @workgroup_size(WG)
fn merge_block(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let base = wid.x * BLOCK;
    if (base >= params.n_padded) {
        return;
    }
    load_block(base, lid.x);
    for (var j = BLOCK >> 1u; j > 0u; j >>= 1u) {
        compare_in_block(lid.x, base, stage.k, j);
        workgroupBarrier();
    }
    store_block(base, lid.x);
}
