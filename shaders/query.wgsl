// query.wgsl — the candidates of a neighbour query (paper §7.1–7.2), prepended after
// common.wgsl to the shaders that declare `cell_range` (src/gpu/shader.rs, `QUERY`): the
// particles of the block of 3^DIM cells around x_i's cell (grid: 3×3 in 2D) or of their
// hash slots, in that order and, within a cell, in sorted order — the order of the
// neighbour lists and so of every sum over neighbours.
//
// On the grid `cell_range` holds [start, end) of every cell's run in the sorted pairs, an
// empty cell's run empty at the place it would be (the counting sort's `run_starts`, or
// neighbors.wgsl `cell_ranges`). So the three cells of a row along x, consecutive keys,
// are one range of the sorted order: a query walks BLOCK_ROWS runs (one loop each)
// instead of BLOCK_CELLS cells. (On the hash, whose slots are walked one by one, an empty
// slot need only be empty.) A row that crosses the periodic edge (x_i in the first or
// last column) is two ranges, walked as one run that jumps once.
//
// Grid runs also carry the periodic image of the cells they visit: x_i − x_j − shift is
// the pair's minimum image, with no division (min_image's d/L and round). The shift is
// the one through which the cell is adjacent to x_i's cell; where |x_i − x_j − shift| <
// support ≤ L/3, that image is the minimum one and min_image returns the same bits, and
// where it is not, min_image's distance too is ≥ the support. It holds for positions that
// are the ones the table was built from (`density`, `neighbour_lists`, `kernel_sum`);
// passes on positions that moved since (the colour field) take `min_image` per candidate.

const NO_WRAP: u32 = 0xffffffffu;

// `left` candidates from sorted slot `j`; at slot `wrap_at` the run continues at
// `wrap_to` with the image `shift2` (NO_WRAP: it does not).
struct Run {
    j: u32,
    left: u32,
    wrap_at: u32,
    wrap_to: u32,
    shift: vecf,
    shift2: vecf,
}

// Runs of a query: the block's rows on the grid, or its hash slots.
fn query_runs() -> u32 {
    return select(BLOCK_ROWS, BLOCK_CELLS, search_hash());
}

// What `query_run` needs besides the cell: the block's slots (hash; unused on the grid).
fn query_slots(c: vecu) -> array<u32, BLOCK_CELLS> {
    var slots: array<u32, BLOCK_CELLS>;
    if (search_hash()) {
        slots = hash_slots(c);
    }
    return slots;
}

// Run r < query_runs() of the query around cell c (`slots` = query_slots(c)).
fn query_run(c: vecu, slots: array<u32, BLOCK_CELLS>, r: u32) -> Run {
    var run: Run;
    run.wrap_at = NO_WRAP;
    run.wrap_to = 0u;
    run.shift = vecf(0.0);
    run.shift2 = vecf(0.0);
    if (search_hash()) {
        let range = cell_range[slots[r]];
        run.j = range.x;
        run.left = range.y - range.x;
        return run;
    }
    // The dense grid: the row of the block at offset row_offset(r) (x's offset 0), its
    // cells c.x − 1 … c.x + 1. On a periodic axis the rows and columns wrap (t = 0: the
    // row below the first, whose image is a box lower; t = g + 1: above the last); on a
    // bounded one the block ends at the grid's edge (a row beyond it is an empty run).
    let g = params.grid_n.v;
    let box = params.box_size.v;
    let periodic = periodic_axes();
    let t = c + bitcast<vecu>(row_offset(r) + veci(1));
    let below = t == vecu(0u);
    let above = t == g + vecu(1u);
    if (any(!periodic & (below | (t > g)))) {
        run.j = 0u;
        run.left = 0u;
        return run;
    }
    var row = (t + g - vecu(1u)) % g;
    row.x = 0u;
    let base = linear_index(row, g);
    // The image of the row across the other axes' periodic edges.
    var image = select(vecf(0.0), select(select(vecf(0.0), box, above), -box, below), periodic);
    var left = (c.x + g.x - 1u) % g.x;
    var right = (c.x + 1u) % g.x;
    if (!periodic.x) {
        left = select(c.x - 1u, 0u, c.x == 0u);
        right = min(c.x + 1u, g.x - 1u);
    }
    run.j = cell_range[base + left].x;
    let stop = cell_range[base + right].y;
    run.left = stop - run.j;
    // Cell c.x − 1 left of the first or c.x + 1 right of the last: a box to the side.
    image.x = select(0.0, select(0.0, -box.x, c.x == 0u), periodic.x);
    run.shift = image;
    image.x = select(0.0, select(0.0, box.x, c.x == g.x - 1u), periodic.x);
    run.shift2 = image;
    if (left > right) {
        // Cells left … g − 1, then 0 … right.
        run.wrap_at = cell_range[base + g.x - 1u].y;
        run.wrap_to = cell_range[base].x;
        run.left = (run.wrap_at - run.j) + (stop - run.wrap_to);
        if (run.j == run.wrap_at) {
            run.j = run.wrap_to;
            run.shift = run.shift2;
        }
    }
    return run;
}

// Past the candidate run.j.
fn run_next(run: ptr<function, Run>) {
    (*run).left -= 1u;
    (*run).j += 1u;
    if ((*run).j == (*run).wrap_at) {
        (*run).j = (*run).wrap_to;
        (*run).shift = (*run).shift2;
    }
}

// The minimum image of d = x_i − x_j for the run's candidate j (positions the table was
// built from; see above).
fn run_image(run: Run, d: vecf) -> vecf {
    if (search_hash()) {
        return min_image(d);
    }
    return d - run.shift;
}
