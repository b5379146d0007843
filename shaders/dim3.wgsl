// dim3.wgsl — the three-dimensional twin of dim2.wgsl (see there): the space's vector
// types and the functions that spell out its axes, for a build of the shaders in 3D
// (src/gpu/shader.rs `DIMENSION_3D`). Every simulation shader compiles with it
// (tests/shaders.rs); the neighbour search and the benchmark's kernel sum also run in 3D
// (tests/search.rs).

const DIM: u32 = 3u;
// Cells of the block around a cell, 3^DIM, and its rows along x, 3^(DIM−1).
const BLOCK_CELLS: u32 = 27u;
const BLOCK_ROWS: u32 = 9u;

// The third prime of the spatial hash (paper §7.1.1; Teschner et al. 2003).
const HASH_P3: u32 = 83492791u;

alias vecf = vec3<f32>;  // a point or vector of the space
alias vecu = vec3<u32>;  // cell coordinates, cells per axis
alias veci = vec3<i32>;  // signed cell coordinates
alias vecb = vec3<bool>; // a flag per axis

// A spatial vector of a uniform block: 16 bytes in either dimension, so that the blocks
// have one layout (src/sim/params.rs `UniformVec`). Padded by a member rather than by
// @size, which naga's GLSL writer does not honour (gfx-rs/wgpu#4374).
struct UniformVecf {
    v: vecf,
    _pad: f32,
}

struct UniformVecu {
    v: vecu,
    _pad: u32,
}

// Cells of a grid of g cells per axis.
fn cells_of(g: vecu) -> u32 {
    return g.x * g.y * g.z;
}

// Index of cell c in a grid of g cells per axis, x fastest, then y.
fn linear_index(c: vecu, g: vecu) -> u32 {
    return (c.z * g.y + c.y) * g.x + c.x;
}

// Offset of cell k < BLOCK_CELLS of the block around a cell, x fastest, then y.
fn block_offset(k: u32) -> veci {
    return veci(i32(k % 3u) - 1, i32((k / 3u) % 3u) - 1, i32(k / 9u) - 1);
}

// Offset of row r < BLOCK_ROWS of the block around a cell (its x is 0), y fastest.
fn row_offset(r: u32) -> veci {
    return veci(0, i32(r % 3u) - 1, i32(r / 3u) - 1);
}

// Per axis a, bit first + a·stride of bits.
fn axis_bits(bits: u32, first: u32, stride: u32) -> vecb {
    return vecb(
        ((bits >> first) & 1u) != 0u,
        ((bits >> (first + stride)) & 1u) != 0u,
        ((bits >> (first + 2u * stride)) & 1u) != 0u,
    );
}

// The spatial hash of signed cell coordinates before the modulo (paper §7.1.1):
// (c_x p1) xor (c_y p2) xor (c_z p3) in wrapping u32 arithmetic.
fn hash_mix(c: veci) -> u32 {
    return (bitcast<u32>(c.x) * HASH_P1) ^ (bitcast<u32>(c.y) * HASH_P2) ^ (bitcast<u32>(c.z) * HASH_P3);
}

// Site k of an n_side^DIM lattice of spacing dx (cell centres, x fastest, then y).
fn lattice_site(k: u32, n_side: u32, dx: f32) -> vecf {
    return (vecf(f32(k % n_side), f32((k / n_side) % n_side), f32(k / (n_side * n_side))) + 0.5) * dx;
}

// A mirror of two vectors (a, b) per particle (see dim2.wgsl): two texels per particle,
// (a.xyz, b.x) and (b.yz, 0, 0), so that a alone is still one fetch.
const PAIR_TEXELS: u32 = 2u;

fn pair_lo(a: vecf, b: vecf) -> vec4<f32> {
    return vec4<f32>(a, b.x);
}

fn pair_hi(a: vecf, b: vecf) -> vec4<f32> {
    return vec4<f32>(b.yz, 0.0, 0.0);
}

fn pair_a(lo: vec4<f32>) -> vecf {
    return lo.xyz;
}

fn pair_b(lo: vec4<f32>, hi: vec4<f32>) -> vecf {
    return vec3<f32>(lo.w, hi.xy);
}

// A mirror of a scalar s and a vector v per particle (see dim2.wgsl): (s, v.xyz).
fn scalar_pack(s: f32, v: vecf) -> vec4<f32> {
    return vec4<f32>(s, v);
}

fn scalar_vec(t: vec4<f32>) -> vecf {
    return t.yzw;
}

// The curl (see dim2.wgsl): a vector, shown by its magnitude.
alias curlf = vec3<f32>;

fn cross_d(a: vecf, b: vecf) -> curlf {
    return cross(a, b);
}

fn curl_scalar(w: curlf) -> f32 {
    return length(w);
}
