//! A scene as data: the domain (per axis periodic or bounded), the fluid blocks, the
//! solids (walls on the domain's sides, each with a tangential velocity, and rectangular
//! obstacles), the body force, the material (ρ0, ν), a velocity scale (the first time
//! step's CFL limit and the speed colour range), an end time, the initial velocity field
//! and the reference a run is compared with. [`Scene::resolve`] validates a scene and
//! places its particles at a spacing dx: the fluid on a cell-centred lattice per block,
//! and the solids as `layers` rows of boundary particles (Akinci et al. 2012) on the
//! same lattice.
//!
//! Invariants of a resolved scene: every value is finite; each fluid block lies inside
//! the domain, overlaps no obstacle and holds at least one particle; no wall sits on a
//! periodic axis; a periodic axis spans at least three kernel supports (the 3×3 cell
//! query sees distinct cells and the minimum image is unique); particles are numbered
//! block by block, row by row (y outer), so a one-block scene numbers its lattice as
//! `j·n + i`.

use std::fmt;

use crate::kernel::{H_OVER_DX, SUPPORT_OVER_H};

/// Axis-aligned rectangle [min, max] in world units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

impl Rect {
    pub fn size(&self) -> [f64; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }

    /// Whether the open interiors of `self` and `other` intersect.
    pub fn overlaps(&self, other: &Rect) -> bool {
        (0..2).all(|a| self.min[a] < other.max[a] && other.min[a] < self.max[a])
    }

    /// Whether `other` lies within `self` (boundaries included).
    pub fn contains(&self, other: &Rect) -> bool {
        (0..2).all(|a| self.min[a] <= other.min[a] && other.max[a] <= self.max[a])
    }
}

/// The simulated region and, per axis (x, y), whether it wraps around.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain {
    pub rect: Rect,
    pub periodic: [bool; 2],
}

/// A side of the domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
    Bottom,
    Top,
}

impl Side {
    /// The axis the side is normal to (0: x, 1: y).
    pub fn axis(self) -> usize {
        match self {
            Side::Left | Side::Right => 0,
            Side::Bottom | Side::Top => 1,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
            Side::Bottom => "bottom",
            Side::Top => "top",
        }
    }
}

/// A solid wall along one side of the domain, moving along itself at `velocity` (a lid).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    pub side: Side,
    /// Tangential speed: along +x for the bottom and top walls, along +y for the others.
    pub velocity: f64,
}

/// A solid rectangle inside the domain, moving at `velocity`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obstacle {
    pub rect: Rect,
    pub velocity: [f64; 2],
}

/// The fluid's velocity at t = 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitialVelocity {
    Rest,
    /// u = sin x cos y, v = −cos x sin y (paper Eq. 32–33).
    TaylorGreen,
}

/// What `validate` compares a run with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reference {
    None,
    /// The analytic decaying vortex (Eq. 34–35).
    TaylorGreen,
}

/// A scene: everything about a run that is not a numerical setting.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub name: String,
    pub domain: Domain,
    pub fluid: Vec<Rect>,
    pub walls: Vec<Wall>,
    pub obstacles: Vec<Obstacle>,
    /// Body force per unit mass (gravity).
    pub gravity: [f64; 2],
    /// Time over which the body force is ramped on smoothly (`builtin::ramp`); 0: at once.
    pub gravity_ramp: f64,
    pub rho0: f64,
    /// Kinematic viscosity ν.
    pub viscosity: f64,
    /// The largest speed expected at the start: the first time step's CFL limit and the
    /// top of the speed colour range.
    pub velocity_scale: f64,
    /// Simulated time of a whole run.
    pub end_time: f64,
    pub initial_velocity: InitialVelocity,
    pub reference: Reference,
    /// Rows of boundary particles behind each solid surface.
    pub wall_layers: u32,
}

/// Why a scene cannot be simulated: names the part (e.g. `fluid[1]`) and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSpecError(pub String);

impl fmt::Display for SceneSpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SceneSpecError {}

/// A particle of a solid, with the velocity of its solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryParticle {
    pub x: [f64; 2],
    pub v: [f64; 2],
    /// The unit normal of its solid's nearest surface, pointing out of the solid.
    pub normal: [f64; 2],
    /// Its distance below that surface (> 0).
    pub depth: f64,
}

/// A scene placed at one spacing: the particles to simulate.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolved {
    /// Particle spacing.
    pub dx: f64,
    /// Particles per side of each fluid block, in the order of `Scene::fluid`.
    pub block_sides: Vec<[u32; 2]>,
    /// Fluid positions, block by block, row by row (y outer).
    pub fluid: Vec<[f64; 2]>,
    /// Boundary particles of the walls, then of the obstacles.
    pub boundary: Vec<BoundaryParticle>,
}

impl Scene {
    /// The 2D Taylor–Green vortex (paper §8.1): the periodic box [0, 2π]² filled with
    /// fluid, ν = 0.1, peak speed 1, to t = 5.
    pub fn taylor_green() -> Scene {
        let box_size = crate::scene::taylor_green::BOX_SIZE;
        let rect = Rect { min: [0.0, 0.0], max: [box_size, box_size] };
        Scene {
            name: "taylor-green".into(),
            domain: Domain { rect, periodic: [true, true] },
            fluid: vec![rect],
            walls: Vec::new(),
            obstacles: Vec::new(),
            gravity: [0.0, 0.0],
            gravity_ramp: 0.0,
            rho0: 1.0,
            viscosity: 0.1,
            velocity_scale: 1.0,
            end_time: 5.0,
            initial_velocity: InitialVelocity::TaylorGreen,
            reference: Reference::TaylorGreen,
            wall_layers: 3,
        }
    }

    /// The spacing for about `particles` fluid particles: the first block's width holds a
    /// whole number of cells, n = round(width / √(area / particles)) ≥ 1, dx = width / n.
    /// For a square block this is the n × n lattice nearest to `particles`.
    pub fn spacing(&self, particles: u32) -> Result<f64, SceneSpecError> {
        let first = self.fluid.first().ok_or_else(|| SceneSpecError(format!("scene {}: no fluid", self.name)))?;
        if let Some((k, b)) = self.fluid.iter().enumerate().find(|(_, b)| !(b.size()[0] > 0.0 && b.size()[1] > 0.0)) {
            return Err(SceneSpecError(format!(
                "scene {}: fluid[{k}] {:?} … {:?} is empty (no area)",
                self.name, b.min, b.max
            )));
        }
        let area: f64 = self.fluid.iter().map(|b| b.size()[0] * b.size()[1]).sum();
        let width = first.size()[0];
        if !(area > 0.0 && area.is_finite() && particles > 0) {
            return Err(SceneSpecError(format!("scene {}: the fluid has no area", self.name)));
        }
        let n = (width / (area / particles as f64).sqrt()).round().max(1.0);
        Ok(width / n)
    }

    /// Checks the scene and counts its particles at spacing `dx` without placing them:
    /// (fluid particles per block, boundary particles), what `resolve` would make.
    pub fn counts(&self, dx: f64) -> Result<(Vec<[u32; 2]>, u64), SceneSpecError> {
        self.validate(dx)?;
        let blocks = self.fluid.iter().map(|b| cells(b, dx)).collect();
        let area = |[nx, ny]: [u32; 2]| u64::from(nx) * u64::from(ny);
        let walls: u64 = self.walls.iter().map(|w| area(cells(&self.wall_layer_rect(w, dx).0, dx))).sum();
        let obstacles: u64 = self.obstacles.iter().map(|o| area(cells(&o.rect, dx))).sum();
        Ok((blocks, walls + obstacles))
    }

    /// Checks the scene and places its particles at spacing `dx`.
    pub fn resolve(&self, dx: f64) -> Result<Resolved, SceneSpecError> {
        self.validate(dx)?;
        let mut block_sides = Vec::with_capacity(self.fluid.len());
        let mut fluid = Vec::new();
        for block in &self.fluid {
            let [nx, ny] = cells(block, dx);
            block_sides.push([nx, ny]);
            lattice(block.min, dx, nx, ny, &mut fluid);
        }
        let mut boundary = Vec::new();
        for wall in &self.walls {
            let (rect, v) = self.wall_layer_rect(wall, dx);
            let [nx, ny] = cells(&rect, dx);
            let mut x = Vec::new();
            lattice(rect.min, dx, nx, ny, &mut x);
            let r = self.domain.rect;
            // The wall's surface: its outward normal and the particle's depth below it.
            let normal = match wall.side {
                Side::Left => [1.0, 0.0],
                Side::Right => [-1.0, 0.0],
                Side::Bottom => [0.0, 1.0],
                Side::Top => [0.0, -1.0],
            };
            let depth = |x: [f64; 2]| match wall.side {
                Side::Left => r.min[0] - x[0],
                Side::Right => x[0] - r.max[0],
                Side::Bottom => r.min[1] - x[1],
                Side::Top => x[1] - r.max[1],
            };
            boundary.extend(x.into_iter().map(|x| BoundaryParticle { x, v, normal, depth: depth(x) }));
        }
        for obstacle in &self.obstacles {
            let [nx, ny] = cells(&obstacle.rect, dx);
            let mut x = Vec::new();
            lattice(obstacle.rect.min, dx, nx, ny, &mut x);
            boundary.extend(x.into_iter().map(|x| {
                let o = obstacle.rect;
                // The nearest face: (distance inside, outward normal).
                let faces = [
                    (x[0] - o.min[0], [-1.0, 0.0]),
                    (o.max[0] - x[0], [1.0, 0.0]),
                    (x[1] - o.min[1], [0.0, -1.0]),
                    (o.max[1] - x[1], [0.0, 1.0]),
                ];
                let (depth, normal) = faces.into_iter().fold(faces[0], |a, b| if b.0 < a.0 { b } else { a });
                BoundaryParticle { x, v: obstacle.velocity, normal, depth }
            }));
        }
        Ok(Resolved { dx, block_sides, fluid, boundary })
    }

    /// The region of a wall's boundary particles: `wall_layers` rows outside the side, along
    /// the whole side and `wall_layers` rows beyond each of its bounded ends: over the
    /// rows of the wall that meets it there (the bottom and top walls over the side walls',
    /// so the corners are solid), or past an open end (the side walls above an open top),
    /// so that the wall holds its full strength up to the domain's edge and fluid leaves
    /// there only through the open side. And the wall's velocity as a vector.
    fn wall_layer_rect(&self, wall: &Wall, dx: f64) -> (Rect, [f64; 2]) {
        let d = self.wall_layers as f64 * dx;
        let r = self.domain.rect;
        let has = |side: Side| self.walls.iter().any(|w| w.side == side);
        let periodic = self.domain.periodic;
        // The bottom and top walls reach over both bounded ends of x; the side walls over
        // the bounded ends of y where no wall meets them.
        let (x0, x1) = if periodic[0] { (r.min[0], r.max[0]) } else { (r.min[0] - d, r.max[0] + d) };
        let open_end = |side: Side| !periodic[1] && !has(side);
        let y0 = r.min[1] - if open_end(Side::Bottom) { d } else { 0.0 };
        let y1 = r.max[1] + if open_end(Side::Top) { d } else { 0.0 };
        match wall.side {
            Side::Left => (Rect { min: [r.min[0] - d, y0], max: [r.min[0], y1] }, [0.0, wall.velocity]),
            Side::Right => (Rect { min: [r.max[0], y0], max: [r.max[0] + d, y1] }, [0.0, wall.velocity]),
            Side::Bottom => (Rect { min: [x0, r.min[1] - d], max: [x1, r.min[1]] }, [wall.velocity, 0.0]),
            Side::Top => (Rect { min: [x0, r.max[1]], max: [x1, r.max[1] + d] }, [wall.velocity, 0.0]),
        }
    }

    /// Every invariant of the module's header, at spacing `dx`.
    fn validate(&self, dx: f64) -> Result<(), SceneSpecError> {
        let fail = |what: String| Err(SceneSpecError(format!("scene {}: {what}", self.name)));
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let r = self.domain.rect;
        if !(dx > 0.0 && dx.is_finite()) {
            return fail(format!("the particle spacing must be a positive number, got {dx}"));
        }
        if !(finite(&[r.min[0], r.min[1], r.max[0], r.max[1]]) && r.max[0] > r.min[0] && r.max[1] > r.min[1]) {
            return fail(format!("domain {:?} … {:?} is not a rectangle of positive size", r.min, r.max));
        }
        let scalars = [
            ("gravity", self.gravity[0]),
            ("gravity", self.gravity[1]),
            ("gravity_ramp", self.gravity_ramp),
            ("rho0", self.rho0),
            ("viscosity", self.viscosity),
            ("velocity_scale", self.velocity_scale),
            ("end_time", self.end_time),
        ];
        if let Some((key, v)) = scalars.iter().find(|(_, v)| !v.is_finite()) {
            return fail(format!("{key} must be a finite number, got {v}"));
        }
        if self.rho0 <= 0.0 {
            return fail(format!("rho0 must be > 0, got {}", self.rho0));
        }
        if self.viscosity < 0.0 {
            return fail(format!("viscosity must be ≥ 0, got {}", self.viscosity));
        }
        if self.velocity_scale <= 0.0 {
            return fail(format!("velocity_scale must be > 0, got {}", self.velocity_scale));
        }
        if self.gravity_ramp < 0.0 {
            return fail(format!("gravity_ramp must be ≥ 0, got {}", self.gravity_ramp));
        }
        if self.domain.rect.min != [0.0, 0.0] {
            return fail(format!("the domain must start at the origin, got {:?}", self.domain.rect.min));
        }
        if self.end_time <= 0.0 {
            return fail(format!("end_time must be > 0, got {}", self.end_time));
        }
        if self.fluid.is_empty() {
            return fail("it has no fluid block".into());
        }
        let support = SUPPORT_OVER_H * H_OVER_DX * dx;
        for axis in 0..2 {
            let extent = r.size()[axis];
            if self.domain.periodic[axis] && extent < 3.0 * support {
                return fail(format!(
                    "the periodic {} extent {extent} is below three kernel supports (3 × {support:.4} at dx = {dx:.4})",
                    ["x", "y"][axis]
                ));
            }
        }
        for (k, wall) in self.walls.iter().enumerate() {
            if !wall.velocity.is_finite() {
                return fail(format!("walls[{k}] ({}): velocity must be finite", wall.side.name()));
            }
            if self.domain.periodic[wall.side.axis()] {
                return fail(format!(
                    "walls[{k}]: a {} wall on the periodic {} axis",
                    wall.side.name(),
                    ["x", "y"][wall.side.axis()]
                ));
            }
            if self.walls[..k].iter().any(|w| w.side == wall.side) {
                return fail(format!("walls[{k}]: a second {} wall", wall.side.name()));
            }
        }
        if self.walls.iter().any(|_| self.wall_layers == 0) {
            return fail("wall_layers must be ≥ 1 where there are walls".into());
        }
        for (k, o) in self.obstacles.iter().enumerate() {
            let o_r = o.rect;
            if !finite(&[o_r.min[0], o_r.min[1], o_r.max[0], o_r.max[1], o.velocity[0], o.velocity[1]]) {
                return fail(format!("obstacles[{k}]: every value must be finite"));
            }
            if cells(&o_r, dx).contains(&0) {
                return fail(format!("obstacles[{k}] is thinner than one particle spacing ({dx:.4})"));
            }
            if !r.contains(&o_r) {
                return fail(format!("obstacles[{k}] {:?} … {:?} reaches outside the domain", o_r.min, o_r.max));
            }
        }
        for (k, b) in self.fluid.iter().enumerate() {
            if !finite(&[b.min[0], b.min[1], b.max[0], b.max[1]]) {
                return fail(format!("fluid[{k}]: every value must be finite"));
            }
            if cells(b, dx).contains(&0) {
                return fail(format!("fluid[{k}] {:?} … {:?} holds no particle at spacing {dx:.4}", b.min, b.max));
            }
            if !r.contains(b) {
                return fail(format!("fluid[{k}] {:?} … {:?} reaches outside the domain", b.min, b.max));
            }
            if let Some(j) = self.obstacles.iter().position(|o| o.rect.overlaps(b)) {
                return fail(format!("fluid[{k}] overlaps obstacles[{j}]"));
            }
            if let Some(j) = self.fluid[..k].iter().position(|o| o.overlaps(b)) {
                return fail(format!("fluid[{k}] overlaps fluid[{j}]"));
            }
        }
        Ok(())
    }
}

/// Whole cells of spacing `dx` along each side of `rect` (a side within 10⁻⁹ of a
/// multiple of dx counts as that multiple).
fn cells(rect: &Rect, dx: f64) -> [u32; 2] {
    rect.size().map(|s| (s / dx + 1e-9).floor().max(0.0) as u32)
}

/// Appends the cell-centred lattice min + ((i + 0.5) dx, (j + 0.5) dx), j outer.
fn lattice(min: [f64; 2], dx: f64, nx: u32, ny: u32, out: &mut Vec<[f64; 2]>) {
    out.extend(lattice_points(min, nx as usize, ny as usize, dx));
}

/// The cell-centred points (x0 + (i + ½)dx, y0 + (j + ½)dx) for i < nx, j < ny, row by
/// row (j outer): the lattice every fluid block and solid layer is placed on.
pub fn lattice_points(origin: [f64; 2], nx: usize, ny: usize, dx: f64) -> impl Iterator<Item = [f64; 2]> {
    (0..ny)
        .flat_map(move |j| (0..nx).map(move |i| [origin[0] + (i as f64 + 0.5) * dx, origin[1] + (j as f64 + 0.5) * dx]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::taylor_green::{initial_positions, lattice_side, Lattice};

    /// A tank: walls left, right and bottom, open top; the fluid a column in the corner.
    fn tank() -> Scene {
        Scene {
            name: "tank".into(),
            domain: Domain { rect: Rect { min: [0.0, 0.0], max: [4.0, 3.0] }, periodic: [false, false] },
            fluid: vec![Rect { min: [0.0, 0.0], max: [1.0, 2.0] }],
            walls: [Side::Left, Side::Right, Side::Bottom].map(|side| Wall { side, velocity: 0.0 }).to_vec(),
            obstacles: Vec::new(),
            gravity: [0.0, -9.81],
            gravity_ramp: 0.0,
            rho0: 1000.0,
            viscosity: 1e-6,
            velocity_scale: (2.0f64 * 9.81 * 2.0).sqrt(),
            end_time: 1.0,
            initial_velocity: InitialVelocity::Rest,
            reference: Reference::None,
            wall_layers: 3,
        }
    }

    #[test]
    fn taylor_green_is_the_lattice_of_its_scene_bit_for_bit() {
        let scene = Scene::taylor_green();
        for particles in [64, 400, 1500, 6000, 12000] {
            let dx = scene.spacing(particles).unwrap();
            let n = lattice_side(particles);
            assert_eq!(dx.to_bits(), Lattice::new(n).dx.to_bits(), "{particles}: dx");
            let r = scene.resolve(dx).unwrap();
            assert_eq!(r.block_sides, [[n, n]]);
            assert!(r.boundary.is_empty());
            let want = initial_positions(n);
            assert!(r
                .fluid
                .iter()
                .zip(&want)
                .all(|(a, b)| a[0].to_bits() == b[0].to_bits() && a[1].to_bits() == b[1].to_bits()));
            assert_eq!(r.fluid.len(), want.len());
        }
    }

    #[test]
    fn walls_are_layers_outside_the_domain_with_solid_corners() {
        let scene = tank();
        let dx = 0.1;
        let r = scene.resolve(dx).unwrap();
        assert_eq!(r.block_sides, [[10, 20]]);
        assert_eq!(r.fluid.len(), 200);
        // Left and right: 3 × (30 + 3) each, 3 rows past the open top; bottom: 3 × (40 + 2·3).
        assert_eq!(r.boundary.len(), 2 * 99 + 3 * 46);
        let above = |b: &&BoundaryParticle| b.x[1] > 3.0;
        assert_eq!(r.boundary.iter().filter(above).count(), 2 * 9, "the side walls reach 3 rows past the open top");
        assert!(r.boundary.iter().filter(above).all(|b| b.x[1] < 3.3 && !(0.0..4.0).contains(&b.x[0])));
        let inside = |x: &[f64; 2]| (0.0..4.0).contains(&x[0]) && (0.0..3.0).contains(&x[1]);
        assert!(r.boundary.iter().all(|b| !inside(&b.x)), "no boundary particle inside the domain");
        let left_corner = r.boundary.iter().filter(|b| b.x[0] < 0.0 && b.x[1] < 0.0).count();
        let right_corner = r.boundary.iter().filter(|b| b.x[0] > 4.0 && b.x[1] < 0.0).count();
        assert_eq!((left_corner, right_corner), (9, 9), "the bottom corners are filled, 3 × 3 each");
        let mut xs: Vec<[i64; 2]> = r.boundary.iter().map(|b| b.x.map(|c| (c / dx * 2.0).round() as i64)).collect();
        xs.sort();
        xs.dedup();
        assert_eq!(xs.len(), r.boundary.len(), "no two boundary particles coincide");
    }

    #[test]
    fn a_lid_moves_along_itself() {
        let mut scene = tank();
        scene.walls.push(Wall { side: Side::Top, velocity: 1.0 });
        let r = scene.resolve(0.1).unwrap();
        let top: Vec<_> = r.boundary.iter().filter(|b| b.x[1] > 3.0).collect();
        assert_eq!(top.len(), 3 * 46);
        assert!(top.iter().all(|b| b.v == [1.0, 0.0]));
        assert!(r.boundary.iter().filter(|b| b.x[1] < 3.0).all(|b| b.v == [0.0, 0.0]));
    }

    #[test]
    fn the_spacing_fits_whole_cells_into_the_first_block() {
        let scene = tank();
        let dx = scene.spacing(2000).unwrap();
        // Area 2: dx ≈ √(2/2000) = 0.0316, so the unit width holds 32 cells.
        assert_eq!(dx, 1.0 / 32.0);
        assert_eq!(scene.resolve(dx).unwrap().fluid.len(), 32 * 64);
    }

    #[test]
    fn bad_scenes_are_refused_with_the_part_that_is_wrong() {
        let dx = 0.1;
        let refuse = |scene: Scene, needle: &str| {
            let e = scene.resolve(dx).unwrap_err().0;
            assert!(e.starts_with("scene tank: ") && e.contains(needle), "{needle:?} not in {e:?}");
        };
        let mut s = tank();
        s.fluid[0].max[0] = 4.5;
        refuse(s, "fluid[0] [0.0, 0.0] … [4.5, 2.0] reaches outside the domain");
        let mut s = tank();
        s.fluid[0].max[0] = 0.05;
        refuse(s, "fluid[0] [0.0, 0.0] … [0.05, 2.0] holds no particle at spacing 0.1000");
        let mut s = tank();
        s.obstacles.push(Obstacle { rect: Rect { min: [0.5, 0.5], max: [1.5, 1.0] }, velocity: [0.0; 2] });
        refuse(s, "fluid[0] overlaps obstacles[0]");
        let mut s = tank();
        s.fluid.push(Rect { min: [0.5, 1.0], max: [2.0, 2.0] });
        refuse(s, "fluid[1] overlaps fluid[0]");
        let mut s = tank();
        s.domain.periodic[0] = true;
        refuse(s, "walls[0]: a left wall on the periodic x axis");
        let mut s = tank();
        s.gravity[1] = f64::NAN;
        refuse(s, "gravity must be a finite number, got NaN");
        let mut s = tank();
        s.fluid.clear();
        refuse(s, "it has no fluid block");
        let mut s = tank();
        s.walls.push(Wall { side: Side::Bottom, velocity: 0.0 });
        refuse(s, "walls[3]: a second bottom wall");
        let mut s = tank();
        s.domain.periodic = [true, false];
        s.walls.retain(|w| w.side.axis() == 1);
        s.domain.rect.max[0] = 0.5;
        s.fluid[0].max[0] = 0.5;
        refuse(s, "the periodic x extent 0.5 is below three kernel supports");
        let mut s = tank();
        s.rho0 = 0.0;
        refuse(s, "rho0 must be > 0");
        assert!(tank().resolve(f64::INFINITY).unwrap_err().0.contains("particle spacing"));
    }
}
