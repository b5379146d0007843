// radix.wgsl — LSD radix sort of (key, index) pairs by key (after common.wgsl; see
// src/sim/radix.rs): RADIX_BITS bits per pass, every pass stable, so pairs written as
// (key, i) at position i come out in (key, index) order — the same order as the bitonic
// sort. No atomics: each pair's place follows from counts and its position alone.
//
// One pass = radix_histogram (digit counts per tile) → radix_scan (exclusive prefix sum
// over the digit-major count table: where each (digit, tile) run starts in the output) →
// radix_scatter (stable rank of each pair among the tile's pairs of its digit, then the
// write into its run). A tile is RWG threads × PER_THREAD consecutive pairs. Workgroups
// are small and the scans use few barriers: on lavapipe every barrier suspends and resumes
// each SIMD slice of the workgroup.

struct Stage {
    shift: u32, // lowest key bit of this pass's digit
    tiles: u32, // tiles of the whole array
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(1) var<storage, read_write> src: array<vec2<u32>>;
@group(0) @binding(2) var<storage, read_write> dst: array<vec2<u32>>;
@group(0) @binding(3) var<storage, read_write> hist: array<u32>; // RADIX × tiles, digit-major
@group(0) @binding(4) var<uniform> stage: Stage;

// RADIX_BITS, the key bits per pass, is prepended by src/sim/radix.rs (6, or 4 on GL).
const RADIX: u32 = 1u << RADIX_BITS;
const HALF: u32 = RADIX / 2u; // digits per 16-bit half of a counter word
const RWG: u32 = 64u;         // threads per workgroup
const PER_THREAD: u32 = 16u;
const TILE: u32 = 1024u;      // RWG · PER_THREAD (≤ 65535: a count fits 16 bits)

fn digit(key: u32) -> u32 {
    return (key >> stage.shift) & (RADIX - 1u);
}

// Per-thread digit counters, two 16-bit halves per word: word (d mod HALF) · RWG + t holds
// thread t's count of digit d in half d / HALF.
var<workgroup> ranks: array<u32, HALF * RWG>;

// hist[d · tiles + tile] = pairs of the tile whose digit is d: each thread counts its own
// pairs into its own counters (`ranks`, below), then thread d sums digit d's column.
@compute @workgroup_size(RWG)
fn radix_histogram(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let t = lid.x;
    for (var w = 0u; w < HALF; w++) {
        ranks[w * RWG + t] = 0u;
    }
    let base = wid.x * TILE + t * PER_THREAD;
    for (var e = 0u; e < PER_THREAD; e++) {
        let i = base + e;
        if (i < params.n) {
            let d = digit(src[i].x);
            ranks[(d % HALF) * RWG + t] += 1u << ((d / HALF) * 16u);
        }
    }
    workgroupBarrier();
    for (var d = t; d < RADIX; d += RWG) {
        let w = (d % HALF) * RWG;
        let sh = (d / HALF) * 16u;
        var count = 0u;
        for (var k = 0u; k < RWG; k++) {
            count += (ranks[w + k] >> sh) & 0xffffu;
        }
        hist[d * stage.tiles + wid.x] = count;
    }
}

// Exclusive scan of sums[0..RWG) in two levels (8 groups of 8), three barriers.
var<workgroup> sums: array<u32, RWG>;
var<workgroup> group_sums: array<u32, 8>;

// Returns the exclusive prefix of thread t's value v; every thread must call it.
fn exclusive_scan(t: u32, v: u32) -> u32 {
    sums[t] = v;
    workgroupBarrier();
    if (t < 8u) {
        var run = 0u;
        for (var k = 0u; k < 8u; k++) {
            let c = sums[8u * t + k];
            sums[8u * t + k] = run;
            run += c;
        }
        group_sums[t] = run;
    }
    workgroupBarrier();
    if (t == 0u) {
        var run = 0u;
        for (var k = 0u; k < 8u; k++) {
            let c = group_sums[k];
            group_sums[k] = run;
            run += c;
        }
    }
    workgroupBarrier();
    return sums[t] + group_sums[t / 8u];
}

// Exclusive prefix sum of the whole count table, in one workgroup: each thread sums a
// contiguous chunk, the chunk totals are scanned, then each chunk is rewritten.
@compute @workgroup_size(RWG)
fn radix_scan(@builtin(local_invocation_id) lid: vec3<u32>) {
    let t = lid.x;
    let total = RADIX * stage.tiles;
    let per = (total + RWG - 1u) / RWG;
    let begin = min(t * per, total);
    let end = min(begin + per, total);
    var s = 0u;
    for (var i = begin; i < end; i++) {
        s += hist[i];
    }
    var run = exclusive_scan(t, s);
    for (var i = begin; i < end; i++) {
        let c = hist[i];
        hist[i] = run;
        run += c;
    }
}

@compute @workgroup_size(RWG)
fn radix_scatter(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let t = lid.x;
    for (var w = 0u; w < HALF; w++) {
        ranks[w * RWG + t] = 0u;
    }
    // Thread t owns pairs base … base + PER_THREAD − 1: order within the tile is (t, e).
    let base = wid.x * TILE + t * PER_THREAD;
    var items: array<vec2<u32>, PER_THREAD>;
    var before_in_thread: array<u32, PER_THREAD>;
    for (var e = 0u; e < PER_THREAD; e++) {
        let i = base + e;
        if (i < params.n) {
            let pair = src[i];
            let d = digit(pair.x);
            let w = (d % HALF) * RWG + t;
            let sh = (d / HALF) * 16u;
            items[e] = pair;
            before_in_thread[e] = (ranks[w] >> sh) & 0xffffu;
            ranks[w] += 1u << sh;
        }
    }
    workgroupBarrier();
    // Exclusive scan of the words in index order, i.e. digit-major then thread; both
    // halves scan at once (the low halves over digits < HALF, the high ones over the
    // rest), and within one half the prefix of (d, t) minus that of (d, 0) counts the
    // pairs of digit d in threads before t. Thread t rewrites words t·HALF … t·HALF + HALF − 1.
    var s = 0u;
    for (var k = 0u; k < HALF; k++) {
        s += ranks[t * HALF + k];
    }
    var run = exclusive_scan(t, s);
    for (var k = 0u; k < HALF; k++) {
        let c = ranks[t * HALF + k];
        ranks[t * HALF + k] = run;
        run += c;
    }
    workgroupBarrier();
    for (var e = 0u; e < PER_THREAD; e++) {
        let i = base + e;
        if (i < params.n) {
            let pair = items[e];
            let d = digit(pair.x);
            let sh = (d / HALF) * 16u;
            let w = (d % HALF) * RWG;
            let before = ((ranks[w + t] >> sh) & 0xffffu) - ((ranks[w] >> sh) & 0xffffu);
            dst[hist[d * stage.tiles + wid.x] + before + before_in_thread[e]] = pair;
        }
    }
}
