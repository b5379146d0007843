//! Neighbour search on the GPU (paper §7), in two flavours behind one `NeighborSearch`:
//!
//! - **grid**: a dense uniform grid over the domain's box; key = row-major cell index;
//!   `cell_range` has one entry per cell (grid_n.x · grid_n.y [· grid_n.z]), so the three cells of a row
//!   are consecutive keys and one range of the sorted order. A periodic axis wraps; on a
//!   bounded one the edge cells also hold the particles beyond the box (common.wgsl
//!   `cell_of` clamps), and a query's block of 3^d cells ends at the grid's edge.
//! - **hash**: compact hashing (§7.1–7.2, after Ihmsen et al. 2011): key = hash slot
//!   c = ((⌊x/d⌋·p1) xor (⌊y/d⌋·p2) [xor (⌊z/d⌋·p3) in 3D]) mod m, p1 = 73856093,
//!   p2 = 19349663, p3 = 83492791, with a table of m = N slots allocated up front (§7.2);
//!   the cell coordinates may be any i32, so the domain is unbounded (negative coordinates
//!   included), or wrapped into the periodic box.
//!   The particles are sorted by slot, so every non-empty slot's particles form one run of
//!   the sorted array: the runs, in slot order, are the compact list of non-empty cells,
//!   and the table entry of a slot holds its run's [start, end) directly (the handle and
//!   the compact-list entry of Fig. 1 folded into one, which saves an indirection on every
//!   cell visit). `cell_range` has m + 1 entries; the last is always empty and is what the
//!   query visits for a slot repeated among its 3^d cells (common.wgsl, `hash_slots`).
//!
//! The dimension (2 or 3) is that of the particle buffers (`ParticleBuffers::dim`), and
//! the search's shaders are built in it.
//!
//! One build: cell key per particle → sort of (key, index) pairs (`SortMethod`: bitonic,
//! radix or counting, all in (key, index) order) → [start, end) of every key's run (by
//! the counting sort from its prefix sums, every key; else on the grid a binary search
//! per key, every key, an empty cell's run empty where it would be, so that a query
//! takes a row's three cells as one range; on the hash the runs' bounds, into a table
//! emptied with the keys) → gather the particle data into sorted order. The cell size d is
//! ≥ the support radius (L / ⌊L / support⌋ in the periodic box; the support itself when
//! unbounded), so the 3^d cells around a particle hold all its neighbours. Queries:
//! shaders/query.wgsl (the grid's 3^d cells as 3^(d−1) row ranges, the hash's 3^d slots),
//! used by every pass that walks the cells.

use crate::dim::Dim;
use crate::gpu::shader::module_with_common_in;
use crate::gpu::util::{bind_group, bind_group_with, compute_pipeline, storage, storage_init, Resource};
use crate::sim::params::SimParams;
use crate::sim::particles::ParticleBuffers;
use crate::sim::sort::{PairSort, SortMethod};
use crate::sim::workgroups;

/// `params.search` bit: compact hashing (else the dense grid). Twin of common.wgsl.
pub const SEARCH_HASH: u32 = 1;
/// `params.search` bit: x is bounded — no minimum image, no cell wrap in x (hash only).
pub const SEARCH_OPEN_X: u32 = 2;
/// `params.search` bit: y is bounded, likewise.
pub const SEARCH_OPEN_Y: u32 = 4;
/// `params.search` bit: z is bounded, likewise (3D).
pub const SEARCH_OPEN_Z: u32 = 8;
/// `params.search` bits of a plane bounded on both axes.
pub const SEARCH_UNBOUNDED: u32 = SEARCH_OPEN_X | SEARCH_OPEN_Y;
/// `params.search` bits of a space bounded on all three axes.
pub const SEARCH_UNBOUNDED_3D: u32 = SEARCH_UNBOUNDED | SEARCH_OPEN_Z;
/// Primes of the spatial hash (paper §7.1.1).
pub const HASH_P1: u32 = 73_856_093;
pub const HASH_P2: u32 = 19_349_663;
pub const HASH_P3: u32 = 83_492_791;

/// Which neighbour search a simulation uses (`--neighbors`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NeighborMethod {
    /// Dense uniform grid over the domain's box.
    Grid,
    /// Compact hashing (paper §7.1–7.2), a table of N slots.
    Hash,
}

impl NeighborMethod {
    /// The default of `--neighbors`: the faster in `iisph bench --neighbors`
    /// (docs/performance.md).
    pub const DEFAULT: NeighborMethod = NeighborMethod::Grid;
    pub const ALL: [NeighborMethod; 2] = [NeighborMethod::Grid, NeighborMethod::Hash];

    pub fn name(self) -> &'static str {
        match self {
            NeighborMethod::Grid => "grid",
            NeighborMethod::Hash => "hash",
        }
    }

    /// `params.search` of this method in the periodic box.
    pub fn search_bits(self) -> u32 {
        match self {
            NeighborMethod::Grid => 0,
            NeighborMethod::Hash => SEARCH_HASH,
        }
    }
}

/// CPU twin of `hash_cell` in common.wgsl: ((cx·p1) xor (cy·p2)) mod m in wrapping u32
/// arithmetic on the two's-complement bits of the signed cell coordinates.
pub fn hash_cell(cx: i32, cy: i32, m: u32) -> u32 {
    ((cx as u32).wrapping_mul(HASH_P1) ^ (cy as u32).wrapping_mul(HASH_P2)) % m
}

/// The 3D `hash_cell` (dim3.wgsl `hash_mix`): ((cx·p1) xor (cy·p2) xor (cz·p3)) mod m.
pub fn hash_cell_3d(c: [i32; 3], m: u32) -> u32 {
    ((c[0] as u32).wrapping_mul(HASH_P1) ^ (c[1] as u32).wrapping_mul(HASH_P2) ^ (c[2] as u32).wrapping_mul(HASH_P3))
        % m
}

/// The `params.search` bits of the axes that do not wrap (`SEARCH_OPEN_X` for axis 0, …),
/// for the axes' `periodic` flags.
pub fn open_bits(periodic: &[bool]) -> u32 {
    periodic.iter().enumerate().filter(|(_, &wraps)| !wraps).fold(0, |bits, (a, _)| bits | SEARCH_OPEN_X << a)
}

/// The cell size d and the cells per axis of a domain of sides `size` whose axes
/// `periodic` wrap, for a kernel of `support`: one d for every axis, the first periodic
/// axis's L / ⌊L / support⌋ (so its cells tile the period), else the support itself;
/// ⌊L / support⌋ cells on a periodic axis, ⌈L / d⌉ (at least one) on a bounded one.
pub fn grid_for(size: &[f64], periodic: &[bool], support: f64) -> (f64, Vec<u32>) {
    assert_eq!(size.len(), periodic.len());
    let cell_size = (0..size.len()).find(|&a| periodic[a]).map_or(support, |a| size[a] / (size[a] / support).floor());
    let grid = size
        .iter()
        .zip(periodic)
        .map(|(&l, &wraps)| if wraps { (l / support).floor() as u32 } else { (l / cell_size).ceil().max(1.0) as u32 })
        .collect();
    (cell_size, grid)
}

/// Entries of `cell_range` for the search described by `p` in dimension `dim`.
pub fn table_len(p: &SimParams, dim: Dim) -> u32 {
    if p.search & SEARCH_HASH != 0 {
        p.hash_size + 1
    } else {
        dim.cells(&p.grid_n)
    }
}

/// Who writes the search's table of [start, end) per key each build.
#[derive(Clone, Copy, PartialEq)]
enum TableFill {
    /// The sort (counting: every key, from its prefix sums).
    Sort,
    /// `cell_ranges`: a binary search per key, so every key has its place (the grid).
    Search,
    /// `cell_keys_clearing` empties it and `run_ranges` writes the non-empty runs (the
    /// hash after the bitonic or radix sort: its query needs only empty slots empty).
    Runs,
}

pub struct NeighborSearch {
    /// (key, particle index) in sorted order, the first n used (bitonic: n_padded long,
    /// the padding (u32::MAX, u32::MAX) written once at creation).
    pub pairs: wgpu::Buffer,
    /// [start, end) of each cell (grid) or hash slot (hash, plus the empty entry m) in
    /// sorted order.
    pub cell_range: wgpu::Buffer,
    sort: PairSort,
    method: NeighborMethod,
    sort_method: SortMethod,
    /// The keys (and, for `TableFill::Runs`, the emptied table).
    keys: wgpu::ComputePipeline,
    /// Invocations of the keys' pass.
    keys_items: u32,
    /// The table's own pass and its invocations, unless the sort writes the table.
    ranges: Option<(wgpu::ComputePipeline, wgpu::BindGroup, u32)>,
    reorder: wgpu::ComputePipeline,
    /// The pressure's gather (its own pass: WebGPU's 8 storage buffers per stage).
    reorder_p: wgpu::ComputePipeline,
    /// Per parity b: keys (reads set b), reorder (set b → set 1 − b).
    keys_bind: [wgpu::BindGroup; 2],
    reorder_bind: [wgpu::BindGroup; 2],
    reorder_p_bind: [wgpu::BindGroup; 2],
    n: u32,
    table_len: u32,
    /// Whether the pressure moves with its particle: only a warm start reads it
    /// (p⁰ = f·p(t − Δt)); from p⁰ = 0 `predict` overwrites it unread.
    carry_pressure: bool,
}

impl NeighborSearch {
    /// The search that `p.search` describes over `particles`, in their dimension,
    /// sorting with `sort`.
    pub fn new(
        device: &wgpu::Device,
        p: &SimParams,
        params: &wgpu::Buffer,
        particles: &ParticleBuffers,
        sort: SortMethod,
    ) -> NeighborSearch {
        let hash = p.search & SEARCH_HASH != 0;
        assert!(!hash || p.hash_size >= 1, "a hash table needs at least one slot");
        assert!(p.n >= 1);
        let method = if hash { NeighborMethod::Hash } else { NeighborMethod::Grid };
        let dim = particles.dim;
        let module = module_with_common_in(device, dim, "neighbors.wgsl", include_str!("../../shaders/neighbors.wgsl"));
        let table_len = table_len(p, dim);
        let key_bound = if hash { p.hash_size } else { dim.cells(&p.grid_n) };
        let pairs = storage_init(device, "pairs", &vec![0xff; 8 * sort.buffer_len(p.n) as usize]);
        let cell_range = storage(device, "cell_range", 8 * table_len as u64);
        let pair_sort = PairSort::new(device, sort, params, &pairs, p, key_bound, Some(&cell_range));
        // Who writes the table: the counting sort every key; else on the grid a binary
        // search per key (every key: its rows are walked as ranges), on the hash the runs'
        // bounds into a table the keys' pass empties (its slots are walked one by one).
        let fill = if pair_sort.writes_table() {
            TableFill::Sort
        } else if hash {
            TableFill::Runs
        } else {
            TableFill::Search
        };
        let keys =
            compute_pipeline(device, &module, if fill == TableFill::Runs { "cell_keys_clearing" } else { "cell_keys" });
        let keys_items = if fill == TableFill::Runs { p.n.max(table_len) } else { p.n };
        let ranges = match fill {
            TableFill::Sort => None,
            TableFill::Search => Some(("cell_ranges", table_len)),
            TableFill::Runs => Some(("run_ranges", p.n)),
        }
        .map(|(entry, items)| {
            let pipeline = compute_pipeline(device, &module, entry);
            let bind = bind_group(device, &pipeline, entry, &[(0, params), (1, &pairs), (2, &cell_range)]);
            (pipeline, bind, items)
        });
        let reorder = compute_pipeline(device, &module, "reorder");
        let reorder_p = compute_pipeline(device, &module, "reorder_pressure");
        let sets = &particles.sets;
        let unsorted = pair_sort.input(&pairs);
        let keys_bind = [0, 1].map(|b| {
            let mut entries = vec![(0, params), (1, unsorted), (3, &sets[b].pos)];
            if fill == TableFill::Runs {
                entries.push((2, &cell_range));
            }
            bind_group(device, &keys, "cell_keys", &entries)
        });
        let reorder_bind = [0, 1].map(|b| {
            use Resource::{Buffer, Texture};
            let (src, dst) = (&sets[b], &sets[1 - b]);
            let entries = [
                (0, Buffer(params)),
                (1, Buffer(&pairs)),
                (3, Buffer(&src.pos)),
                (4, Buffer(&src.vel)),
                (5, Buffer(&src.id)),
                (6, Buffer(&dst.pos)),
                (7, Buffer(&dst.vel)),
                (8, Buffer(&dst.id)),
                (11, Texture(&particles.mirrors.xv.view)),
            ];
            bind_group_with(device, &reorder, "reorder", &entries)
        });
        let reorder_p_bind = [0, 1].map(|b| {
            let (src, dst) = (&sets[b], &sets[1 - b]);
            bind_group(device, &reorder_p, "reorder_pressure", &[(0, params), (1, &pairs), (9, &src.p), (10, &dst.p)])
        });
        NeighborSearch {
            pairs,
            cell_range,
            sort: pair_sort,
            method,
            sort_method: sort,
            keys,
            keys_items,
            ranges,
            reorder,
            reorder_p,
            keys_bind,
            reorder_bind,
            reorder_p_bind,
            n: p.n,
            table_len,
            carry_pressure: p.warm_start != 0.0,
        }
    }

    /// Records a whole search for a substep of parity `b`: `encode_build`, then
    /// `encode_reorder`; afterwards set 1 − b holds the particles in sorted order and
    /// `cell_range` indexes it.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, b: usize) {
        self.encode_build(pass, b);
        self.encode_reorder(pass, b);
    }

    /// Keys of set b → sort → cell ranges (the sorted pairs index set b).
    pub fn encode_build(&self, pass: &mut wgpu::ComputePass<'_>, b: usize) {
        pass.set_pipeline(&self.keys);
        pass.set_bind_group(0, &self.keys_bind[b], &[]);
        pass.dispatch_workgroups(workgroups(self.keys_items), 1, 1);
        self.sort.encode(pass);
        if let Some((pipeline, bind, items)) = &self.ranges {
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind, &[]);
            pass.dispatch_workgroups(workgroups(*items), 1, 1);
        }
    }

    /// Gathers set b into sorted order in set 1 − b (after `encode_build`).
    pub fn encode_reorder(&self, pass: &mut wgpu::ComputePass<'_>, b: usize) {
        pass.set_pipeline(&self.reorder);
        pass.set_bind_group(0, &self.reorder_bind[b], &[]);
        pass.dispatch_workgroups(workgroups(self.n), 1, 1);
        if self.carry_pressure {
            pass.set_pipeline(&self.reorder_p);
            pass.set_bind_group(0, &self.reorder_p_bind[b], &[]);
            pass.dispatch_workgroups(workgroups(self.n), 1, 1);
        }
    }

    pub fn method(&self) -> NeighborMethod {
        self.method
    }

    pub fn sort_method(&self) -> SortMethod {
        self.sort_method
    }

    /// Entries of `cell_range`.
    pub fn table_len(&self) -> u32 {
        self.table_len
    }

    /// Dispatches per build and reorder (for reports).
    pub fn dispatches(&self) -> usize {
        2 + usize::from(self.ranges.is_some()) + usize::from(self.carry_pressure) + self.sort.dispatches()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_bits_name_the_axes_that_do_not_wrap() {
        assert_eq!(open_bits(&[true, true]), 0);
        assert_eq!(open_bits(&[false, true]), SEARCH_OPEN_X);
        assert_eq!(open_bits(&[false, false]), SEARCH_UNBOUNDED);
        assert_eq!(open_bits(&[true, true, false]), SEARCH_OPEN_Z);
        assert_eq!(open_bits(&[false; 3]), SEARCH_UNBOUNDED_3D);
    }

    #[test]
    fn grids_tile_periodic_axes_and_cover_bounded_ones() {
        let (d, g) = grid_for(&[6.0, 6.0, 6.0], &[true; 3], 1.1);
        assert_eq!(g, [5, 5, 5]);
        assert!((d - 1.2).abs() < 1e-12);
        let (d, g) = grid_for(&[6.0, 2.5, 1.0], &[true, false, false], 1.1);
        assert_eq!(g, [5, 3, 1]);
        assert!((d - 1.2).abs() < 1e-12);
        let (d, g) = grid_for(&[3.0, 1.0], &[false, false], 1.1);
        assert_eq!((d, g), (1.1, vec![3, 1]));
    }

    #[test]
    fn the_3d_hash_mixes_the_third_prime() {
        assert_eq!(hash_cell_3d([0, 0, 1], u32::MAX), HASH_P3);
        assert_eq!(hash_cell_3d([3, -2, 0], 1000), hash_cell(3, -2, 1000));
        let c = [-7, 11, -13];
        let want = ((-7i32 as u32).wrapping_mul(HASH_P1)
            ^ 11u32.wrapping_mul(HASH_P2)
            ^ (-13i32 as u32).wrapping_mul(HASH_P3))
            % 977;
        assert_eq!(hash_cell_3d(c, 977), want);
    }

    #[test]
    fn hash_of_negative_cells_is_in_range_and_matches_the_formula() {
        let m = 1000;
        for (cx, cy) in [(0, 0), (-1, 0), (0, -1), (-123_456, 98_765), (i32::MIN, i32::MAX)] {
            let c = hash_cell(cx, cy, m);
            assert!(c < m);
            let want = ((cx as i64 as u64 * HASH_P1 as u64) as u32 ^ (cy as i64 as u64 * HASH_P2 as u64) as u32) % m;
            assert_eq!(c, want);
        }
        assert_eq!(hash_cell(1, 0, u32::MAX), HASH_P1);
        assert_eq!(hash_cell(0, 1, u32::MAX), HASH_P2);
    }
}
