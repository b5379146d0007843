// dim2.wgsl — the space's dimension, prepended first to every simulation shader
// (src/gpu/shader.rs `DIMENSION`): the vector types of a point, of a cell and of a flag
// per axis, and the few functions whose body spells out the axes. The shaders after it
// write positions, cells and blocks in these terms, so that another dimension is another
// file of this shape rather than a second copy of the solver; the texture mirrors of two
// vectors per particle, or of a scalar and a vector, go through `pair_lo` … `scalar_vec`
// below.

const DIM: u32 = 2u;
// Cells of the block around a cell that a query visits, 3^DIM, and its rows along x
// (the dense grid walks a row's three cells as one run), 3^(DIM−1).
const BLOCK_CELLS: u32 = 9u;
const BLOCK_ROWS: u32 = 3u;

alias vecf = vec2<f32>;  // a point or vector of the space
alias vecu = vec2<u32>;  // cell coordinates, cells per axis
alias veci = vec2<i32>;  // signed cell coordinates
alias vecb = vec2<bool>; // a flag per axis

// A spatial vector of a uniform block: 16 bytes in either dimension, so that the blocks
// have one layout (src/sim/params.rs `UniformVec`). Padded by a member rather than by
// @size, which naga's GLSL writer does not honour (gfx-rs/wgpu#4374).
struct UniformVecf {
    v: vecf,
    _pad: vec2<f32>,
}

struct UniformVecu {
    v: vecu,
    _pad: vec2<u32>,
}

// Cells of a grid of g cells per axis.
fn cells_of(g: vecu) -> u32 {
    return g.x * g.y;
}

// Index of cell c in a grid of g cells per axis, x fastest.
fn linear_index(c: vecu, g: vecu) -> u32 {
    return c.y * g.x + c.x;
}

// Offset of cell k < BLOCK_CELLS of the block around a cell, x fastest.
fn block_offset(k: u32) -> veci {
    return veci(i32(k % 3u) - 1, i32(k / 3u) - 1);
}

// Offset of row r < BLOCK_ROWS of the block around a cell (its x is 0).
fn row_offset(r: u32) -> veci {
    return veci(0, i32(r) - 1);
}

// Per axis a, bit first + a·stride of bits.
fn axis_bits(bits: u32, first: u32, stride: u32) -> vecb {
    return vecb(((bits >> first) & 1u) != 0u, ((bits >> (first + stride)) & 1u) != 0u);
}

// The spatial hash of signed cell coordinates before the modulo: the coordinates times
// one prime each, combined by xor (Teschner et al. 2003), in wrapping u32 arithmetic.
fn hash_mix(c: veci) -> u32 {
    return (bitcast<u32>(c.x) * HASH_P1) ^ (bitcast<u32>(c.y) * HASH_P2);
}

// Site k of an n_side^DIM lattice of spacing dx (cell centres, x fastest).
fn lattice_site(k: u32, n_side: u32, dx: f32) -> vecf {
    return (vecf(f32(k % n_side), f32(k / n_side)) + 0.5) * dx;
}

// A mirror of two vectors (a, b) per particle (src/sim/mirror.rs): PAIR_TEXELS rgba32
// texels per particle, `pair_texel(j, t)` in common.wgsl. In 2D one texel, (a.xy, b.xy);
// `pair_lo` is its texel 0 and `pair_hi` its texel 1 (none here), `pair_a` reads a from
// texel 0 alone and `pair_b` reads b from both.
const PAIR_TEXELS: u32 = 1u;

fn pair_lo(a: vecf, b: vecf) -> vec4<f32> {
    return vec4<f32>(a, b);
}

fn pair_hi(a: vecf, b: vecf) -> vec4<f32> {
    return vec4<f32>(0.0);
}

fn pair_a(lo: vec4<f32>) -> vecf {
    return lo.xy;
}

fn pair_b(lo: vec4<f32>, hi: vec4<f32>) -> vecf {
    return lo.zw;
}

// A mirror of a scalar s and a vector v per particle (q_j with x_j): one texel in either
// dimension, (s, 0, v.xy) here; s is its .x.
fn scalar_pack(s: f32, v: vecf) -> vec4<f32> {
    return vec4<f32>(s, 0.0, v);
}

fn scalar_vec(t: vec4<f32>) -> vecf {
    return t.zw;
}

// The curl of the space, ∇ × v: a scalar in 2D (its z component), a vector in 3D.
// `cross_d` is a × b in these terms, and `curl_scalar` what a colour map shows of a curl
// (ω_z itself here; |ω| in 3D).
alias curlf = f32;

fn cross_d(a: vecf, b: vecf) -> curlf {
    return a.x * b.y - a.y * b.x;
}

fn curl_scalar(w: curlf) -> f32 {
    return w;
}
