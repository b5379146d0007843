//! Render and frame-output tests: colours (each disc in its palette index, viridis ends and
//! middle, background; frames are palette indices, expanded here through the renderer's
//! palette; the speeds' indices are computed here as the colour pass computes them, which
//! tests/outputs.rs holds the colour pass to),
//! orientation, row padding at sizes whose rows are not 256-byte multiples, the GL
//! backend, determinism, and `FrameWriter` (decodable PNGs, no temporary files left,
//! errors instead of panics).

use std::f32::consts::TAU;
use std::path::Path;
use std::time::Instant;

mod common;
use common::Scratch;

use iisph::gpu::{util, BackendChoice, Gpu, GpuError, GpuOptions};
use iisph::output::FrameWriter;
use iisph::render::palette::{self, Palette};
use iisph::render::particles::MIN_DIAMETER_PX;
use iisph::render::{ParticleRenderer, RenderSettings, ViewRect};

const L: f32 = TAU;

/// viridis at t = 0, 0.25, 0.5, 0.75, 1 as 8-bit sRGB: matplotlib's 256-entry table
/// (`matplotlib._cm_listed._viridis_data`), interpolated at t·255, times 255, rounded.
const VIRIDIS_0: [u8; 3] = [68, 1, 84];
const VIRIDIS_025: [u8; 3] = [59, 82, 139];
const VIRIDIS_05: [u8; 3] = [33, 144, 140];
const VIRIDIS_075: [u8; 3] = [93, 201, 99];
const VIRIDIS_1: [u8; 3] = [253, 231, 37];
/// sRGB (0.05, 0.05, 0.07) × 255, rounded.
const BACKGROUND: [u8; 3] = [13, 13, 18];

/// One particle to draw: position (world units) and velocity (its colour: the speed on
/// viridis).
#[derive(Clone, Copy)]
struct P {
    pos: [f32; 2],
    vel: [f32; 2],
}

fn p(x: f32, y: f32, vx: f32, vy: f32) -> P {
    P { pos: [x, y], vel: [vx, vy] }
}

fn settings(size: u32, disc_diameter: f32) -> RenderSettings {
    RenderSettings::square(size, L, disc_diameter)
}

fn open(backend: Option<BackendChoice>) -> Result<Gpu, GpuError> {
    Gpu::new(&GpuOptions { backend, ..Default::default() })
}

/// Uploads the particles, renders one frame, reads it back.
fn render(gpu: &Gpu, settings: RenderSettings, particles: &[P]) -> Vec<u8> {
    let renderer = ParticleRenderer::new(gpu, settings);
    render_with(gpu, &renderer, particles)
}

fn render_with(gpu: &Gpu, renderer: &ParticleRenderer, particles: &[P]) -> Vec<u8> {
    render_count(gpu, renderer, particles, particles.len() as u32)
}

/// Renders the first `count` of `particles` (which must not be empty), speeds over [0, 1];
/// RGBA8.
fn render_count(gpu: &Gpu, renderer: &ParticleRenderer, particles: &[P], count: u32) -> Vec<u8> {
    pal().to_rgba(&render_indices(gpu, renderer, particles, count))
}

/// `render_count` as the frame's palette indices.
fn render_indices(gpu: &Gpu, renderer: &ParticleRenderer, particles: &[P], count: u32) -> Vec<u8> {
    draw_indices(gpu, renderer, particles, &speed_indices(particles, [0.0, 1.0]), count)
}

/// The palette index of each particle's speed on `[lo, hi]`, as color_field.wgsl computes
/// it (palette.wgsl `map_index`): t = (|v| − lo)/(hi − lo) in f32, clamped, quantised.
fn speed_indices(particles: &[P], [lo, hi]: [f32; 2]) -> Vec<u32> {
    particles.iter().map(|p| u32::from(palette::map_index((p.vel[0].hypot(p.vel[1]) - lo) / (hi - lo)))).collect()
}

/// The first `count` of `particles` drawn in the palette indices `colors`; the frame's
/// palette indices.
fn draw_indices(gpu: &Gpu, renderer: &ParticleRenderer, particles: &[P], colors: &[u32], count: u32) -> Vec<u8> {
    let pos: Vec<[f32; 2]> = particles.iter().map(|p| p.pos).collect();
    let pos = util::storage_init(&gpu.device, "pos", bytemuck::cast_slice(&pos));
    let colors = util::storage_init(&gpu.device, "colors", bytemuck::cast_slice(colors));
    let bind = renderer.bind_field(gpu, &pos, &colors);
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    renderer.encode(&mut encoder, &bind, count);
    gpu.queue.submit([encoder.finish()]);
    let frame = renderer.read_frame(gpu);
    let (w, h) = renderer.dimensions();
    assert_eq!(frame.len(), (w * h) as usize, "tightly packed palette indices");
    frame
}

/// Pixel (column, row), row 0 at the top.
fn pixel(frame: &[u8], size: u32, col: u32, row: u32) -> [u8; 4] {
    let i = ((row * size + col) * 4) as usize;
    frame[i..i + 4].try_into().unwrap()
}

fn close(got: [u8; 4], want: [u8; 3], tol: u8) -> bool {
    got[3] == 255 && (0..3).all(|c| got[c].abs_diff(want[c]) <= tol)
}

#[track_caller]
fn assert_pixel(frame: &[u8], size: u32, col: u32, row: u32, want: [u8; 3], tol: u8) {
    let got = pixel(frame, size, col, row);
    assert!(close(got, want, tol), "pixel ({col}, {row}) of {size}²: got {got:?}, want {want:?} ±{tol}");
}

/// Checks every pixel whose centre lies clearly inside one disc (colour `want`) or
/// clearly outside all of them (background); pixels within ¾ px of an edge are skipped.
/// Returns how many pixels were inside a disc.
#[track_caller]
fn check_discs(frame: &[u8], s: &RenderSettings, discs: &[([f32; 2], [u8; 3])], tol: u8) -> usize {
    assert!(s.width == s.height && s.view == ViewRect::square(L), "a square frame of the box");
    let size = s.width;
    let px = L / size as f32;
    let r = 0.5 * s.disc_diameter.max(MIN_DIAMETER_PX * px);
    let margin = 0.75 * px;
    let mut inside = 0;
    let mut bad = Vec::new();
    for row in 0..size {
        for col in 0..size {
            let x = (col as f32 + 0.5) * px;
            let y = (size as f32 - row as f32 - 0.5) * px;
            let dist = |c: [f32; 2]| ((x - c[0]).powi(2) + (y - c[1]).powi(2)).sqrt();
            let got = pixel(frame, size, col, row);
            let want = if let Some(&(_, colour)) = discs.iter().find(|(c, _)| dist(*c) < r - margin) {
                inside += 1;
                colour
            } else if discs.iter().all(|(c, _)| dist(*c) > r + margin) {
                BACKGROUND
            } else {
                continue;
            };
            if !close(got, want, tol) && bad.len() < 8 {
                bad.push(format!("({col}, {row}): got {got:?}, want {want:?}"));
            }
        }
    }
    assert!(bad.is_empty(), "{size}² frame differs from the expected discs ±{tol}: {}", bad.join("; "));
    inside
}

#[test]
fn centre_particle_at_rest_is_viridis_0_on_background() {
    let gpu = common::gpu();
    let s = settings(64, L / 8.0); // 8 px wide
    let frame = render(&gpu, s, &[p(L / 2.0, L / 2.0, 0.0, 0.0)]);
    for (col, row) in [(31, 31), (32, 32), (31, 32), (32, 31)] {
        assert_pixel(&frame, 64, col, row, VIRIDIS_0, 0);
    }
    for (col, row) in [(0, 0), (63, 0), (0, 63), (63, 63)] {
        assert_pixel(&frame, 64, col, row, BACKGROUND, 0);
    }
    let inside = check_discs(&frame, &s, &[([L / 2.0, L / 2.0], VIRIDIS_0)], 0);
    assert!(inside >= 24, "only {inside} pixels inside the disc");
}

/// Every disc's pixel is exactly its palette index (index k leaves the vertex stage as
/// k/255 and the R8Unorm target stores k): 16 × 16 discs in every index of the colour maps'
/// steps and the text's, and the solids' grey.
#[test]
fn every_disc_is_drawn_in_its_own_palette_index() {
    let gpu = common::gpu();
    let size = 256;
    let s = settings(size, L / 32.0);
    let mut particles = Vec::new();
    let mut colors = Vec::new();
    for row in 0..16 {
        for col in 0..16 {
            let k = row * 16 + col;
            particles.push(p((col as f32 + 0.5) * L / 16.0, (row as f32 + 0.5) * L / 16.0, 0.0, 0.0));
            colors.push(k as u32);
        }
    }
    let renderer = ParticleRenderer::new(&gpu, s);
    let frame = draw_indices(&gpu, &renderer, &particles, &colors, particles.len() as u32);
    for (q, &k) in particles.iter().zip(&colors) {
        let col = (q.pos[0] / L * size as f32) as u32;
        let row = ((1.0 - q.pos[1] / L) * size as f32) as u32;
        assert_eq!(u32::from(frame[(row * size + col) as usize]), k, "disc at ({col}, {row})");
    }
}

#[test]
fn speed_maps_through_viridis_on_a_fixed_clamped_scale() {
    let gpu = common::gpu();
    let s = settings(128, L / 16.0);
    let y = L / 2.0;
    let xs = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0].map(|i| i * L / 7.0);
    let particles = [
        p(xs[0], y, 3.0, 4.0),  // |v| = 5: clamped to viridis(1)
        p(xs[1], y, -0.6, 0.8), // |v| = 1
        p(xs[2], y, 0.0, -0.5), // 0.5
        p(xs[3], y, 0.25, 0.0), // 0.25
        p(xs[4], y, 0.0, 0.75), // 0.75
        p(xs[5], y, 0.0, 0.0),  // 0
    ];
    let frame = render(&gpu, s, &particles);
    let want = [VIRIDIS_1, VIRIDIS_1, VIRIDIS_05, VIRIDIS_025, VIRIDIS_075, VIRIDIS_0];
    let discs: Vec<_> = particles.iter().zip(want).map(|(p, w)| (p.pos, w)).collect();
    // The palette holds 238 steps interpolated from 52 of the 256 table entries: the
    // nearest step to t, and at most 0.62 of a table step off, plus the sRGB round trip.
    check_discs(&frame, &s, &discs, 1);
    // The ends are table entries: exact.
    for (i, want) in [(0, VIRIDIS_1), (1, VIRIDIS_1), (5, VIRIDIS_0)] {
        let col = (xs[i] / L * 128.0) as u32;
        assert_pixel(&frame, 128, col, 64, want, 0);
    }

    // A range that does not start at 0: 3 in [2, 4] is the middle, 1 is clamped to 0.
    let particles = [p(xs[1], y, 3.0, 0.0), p(xs[3], y, 1.0, 0.0), p(xs[5], y, 0.0, 9.0)];
    let renderer = ParticleRenderer::new(&gpu, s);
    let indices = draw_indices(&gpu, &renderer, &particles, &speed_indices(&particles, [2.0, 4.0]), 3);
    let frame = pal().to_rgba(&indices);
    let discs = [(particles[0].pos, VIRIDIS_05), (particles[1].pos, VIRIDIS_0), (particles[2].pos, VIRIDIS_1)];
    check_discs(&frame, &s, &discs, 1);
}

#[test]
fn small_x_small_y_is_bottom_left() {
    let gpu = common::gpu();
    let size = 100;
    let s = settings(size, L / 20.0); // 5 px
    let frame = render(&gpu, s, &[p(0.1 * L, 0.2 * L, 0.0, 0.0)]);
    // Column 10, row 80 from the top (y = 0.2 L is 20 px above the bottom edge).
    assert_pixel(&frame, size, 10, 79, VIRIDIS_0, 0);
    assert_pixel(&frame, size, 89, 79, BACKGROUND, 0); // mirrored in x
    assert_pixel(&frame, size, 10, 20, BACKGROUND, 0); // mirrored in y
    check_discs(&frame, &s, &[([0.1 * L, 0.2 * L], VIRIDIS_0)], 0);
}

/// Particles near all four corners, the centre and the edges: a row padding mistake
/// shears or shifts them.
fn corner_scene() -> Vec<P> {
    vec![
        p(0.04 * L, 0.04 * L, 0.0, 0.0),
        p(0.96 * L, 0.05 * L, 1.0, 0.0),
        p(0.05 * L, 0.95 * L, 0.0, 0.5),
        p(0.97 * L, 0.97 * L, 2.0, 2.0),
        p(0.5 * L, 0.5 * L, 0.25, 0.0),
        p(0.5 * L, 0.02 * L, 0.0, 0.0),
    ]
}

fn corner_discs(scene: &[P]) -> Vec<([f32; 2], [u8; 3])> {
    let want = [VIRIDIS_0, VIRIDIS_1, VIRIDIS_05, VIRIDIS_1, VIRIDIS_025, VIRIDIS_0];
    scene.iter().zip(want).map(|(p, w)| (p.pos, w)).collect()
}

/// Discs centred on the box's edges and corners: the frame shows the part inside the box
/// (the texture's margin, drawn into but not read back, holds the rest).
#[test]
fn discs_on_the_edges_are_cut_by_the_frame() {
    let gpu = common::gpu();
    let scene = [p(0.0, 0.0, 0.0, 0.0), p(L, 0.5 * L, 1.0, 0.0), p(0.5 * L, L, 0.0, 0.5), p(L, L, 0.25, 0.0)];
    let want = [VIRIDIS_0, VIRIDIS_1, VIRIDIS_05, VIRIDIS_025];
    let discs: Vec<_> = scene.iter().zip(want).map(|(p, w)| (p.pos, w)).collect();
    for size in [64, 101] {
        let s = settings(size, L / 6.0);
        let frame = render(&gpu, s, &scene);
        // viridis(0.25) and (0.5) are the palette's nearest steps: within a level.
        let inside = check_discs(&frame, &s, &discs, 1);
        // A quarter disc in two corners, half discs on two edges: ≈ 1.5 discs of radius
        // size / 12 px.
        let expected = 1.5 * std::f32::consts::PI * (size as f32 / 12.0).powi(2);
        assert!(inside as f32 > 0.6 * expected, "{size}²: {inside} pixels inside discs, expected ≈ {expected:.0}");
        assert_pixel(&frame, size, 0, size - 1, VIRIDIS_0, 0); // bottom left
        assert_pixel(&frame, size, size - 1, 0, VIRIDIS_025, 1); // top right
    }
}

#[test]
fn odd_sizes_read_back_without_row_shear() {
    let gpu = common::gpu();
    let scene = corner_scene();
    for size in [100, 250, 1000, 7, 1] {
        let s = settings(size, L / 25.0);
        let frame = render(&gpu, s, &scene);
        if size >= 100 {
            let inside = check_discs(&frame, &s, &corner_discs(&scene), 1);
            assert!(inside >= 6 * 2, "{size}²: only {inside} pixels inside discs");
            // The bottom-left disc sits at the bottom-left of the image.
            let c = (0.04 * size as f32) as u32;
            assert_pixel(&frame, size, c, size - 1 - c, VIRIDIS_0, 0);
        }
    }
}

#[test]
fn identical_input_gives_identical_frames() {
    let gpu = common::gpu();
    let s = settings(250, L / 40.0);
    let renderer = ParticleRenderer::new(&gpu, s);
    let scene = many_particles(3000, 7);
    let a = render_with(&gpu, &renderer, &scene);
    let b = render_with(&gpu, &renderer, &scene);
    assert!(a == b, "two renders of the same particles differ");
    // Drawing nothing gives a clear frame.
    let empty = render_count(&gpu, &renderer, &scene, 0);
    assert!(empty.chunks_exact(4).all(|px| px == [13, 13, 18, 255]));
}

#[test]
fn gl_backend_renders_the_same() {
    let gl = match open(Some(BackendChoice::Gl)) {
        Ok(gpu) => gpu,
        Err(e @ GpuError::NoAdapter { .. }) => {
            println!("NOTE: skipping the GL backend test: {e}");
            return;
        }
        Err(e) => panic!("GL adapter found but unusable: {e}"),
    };
    println!("GL adapter: {}", gl.adapter_description());
    let s = settings(64, L / 8.0);
    let frame = render(&gl, s, &[p(L / 2.0, L / 2.0, 0.0, 0.0)]);
    check_discs(&frame, &s, &[([L / 2.0, L / 2.0], VIRIDIS_0)], 0);

    let s = settings(100, L / 20.0);
    let frame = render(&gl, s, &[p(0.1 * L, 0.2 * L, 0.0, 0.0)]);
    assert_pixel(&frame, 100, 10, 79, VIRIDIS_0, 0);
    check_discs(&frame, &s, &[([0.1 * L, 0.2 * L], VIRIDIS_0)], 0);

    let scene = corner_scene();
    let vk = common::gpu();
    for size in [100, 250] {
        let s = settings(size, L / 25.0);
        let frame = render(&gl, s, &scene);
        check_discs(&frame, &s, &corner_discs(&scene), 1);
        if vk.info.backend != wgpu::Backend::Gl {
            let other = render(&vk, s, &scene);
            let differ = frame.chunks_exact(4).zip(other.chunks_exact(4)).filter(|(a, b)| a != b).count();
            println!("{size}²: GL vs {}: {differ} pixels differ", vk.adapter_description());
        }
    }
}

/// `n` particles spread over the box with speeds in [0, 1.2), from a fixed seed.
fn many_particles(n: usize, seed: u64) -> Vec<P> {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    (0..n).map(|_| p(next() * L, next() * L, next() * 0.85, next() * 0.85)).collect()
}

#[test]
fn large_frames_work_and_oversized_ones_are_refused() {
    let gpu = common::gpu();
    let size = 4096.min(gpu.limits.max_texture_dimension_2d);
    let s = settings(size, L / 64.0);
    let scene = corner_scene();
    let frame = render(&gpu, s, &scene);
    check_discs(&frame, &s, &corner_discs(&scene), 1);

    let too_big = gpu.limits.max_texture_dimension_2d + 1;
    let new = std::panic::AssertUnwindSafe(|| ParticleRenderer::new(&gpu, settings(too_big, 0.1)));
    let Err(refused) = std::panic::catch_unwind(new) else { panic!("a {too_big}² renderer was accepted") };
    let msg = refused.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(msg.contains("max_texture_dimension_2d"), "{msg}");
}

// ---- FrameWriter ----

/// The palette of speed on viridis without solids (the frames here; the FrameWriter tests).
fn pal() -> Palette {
    Palette::new(iisph::render::color::Colormap::Viridis)
}

/// Palette indices.
fn noise_frame(width: u32, height: u32, seed: u32) -> Vec<u8> {
    let mut x = seed.wrapping_mul(2_654_435_761) | 1;
    (0..width * height)
        .map(|i| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            // Mostly smooth with some noise, like a frame.
            ((i / 64) as u8).wrapping_add((x & 7) as u8)
        })
        .collect()
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn frame_paths_are_zero_padded() {
    let dir = Path::new("out/x");
    assert_eq!(FrameWriter::frame_path(dir, 0), Path::new("out/x/frame_00000.png"));
    assert_eq!(FrameWriter::frame_path(dir, 42), Path::new("out/x/frame_00042.png"));
    assert_eq!(FrameWriter::frame_path(dir, 123_456), Path::new("out/x/frame_123456.png"));
}

#[test]
fn frame_writer_writes_decodable_pngs_and_no_temporaries() {
    let dir = Scratch::created("render-frames");
    let (w, h) = (100, 37);
    let frames: Vec<Vec<u8>> = (0..12).map(|i| noise_frame(w, h, i)).collect();
    let writer = FrameWriter::new(&dir, 3, pal());
    for (i, f) in frames.iter().enumerate() {
        writer.submit(i as u32, w, h, f.clone()).unwrap();
    }
    assert_eq!(writer.finish().unwrap(), 12);
    let expected: Vec<String> = (0..12).map(|i| format!("frame_{i:05}.png")).collect();
    assert_eq!(names(&dir), expected, "exactly the frames, no temporary files");
    for (i, f) in frames.iter().enumerate() {
        let img = image::open(FrameWriter::frame_path(&dir, i as u32)).unwrap().to_rgba8();
        assert_eq!(img.dimensions(), (w, h));
        assert!(img.as_raw() == &pal().to_rgba(f), "frame {i} decodes to different pixels");
    }

    // Same input, same bytes (also with a different number of threads).
    let again = Scratch::created("render-frames-again");
    let writer = FrameWriter::new(&again, 1, pal());
    writer.submit(5, w, h, frames[5].clone()).unwrap();
    assert_eq!(writer.finish().unwrap(), 1);
    let a = std::fs::read(FrameWriter::frame_path(&dir, 5)).unwrap();
    let b = std::fs::read(FrameWriter::frame_path(&again, 5)).unwrap();
    assert!(a == b, "PNG bytes differ for identical input");

    // A rendered frame round-trips too.
    let gpu = common::gpu();
    let scene = corner_scene();
    let renderer = ParticleRenderer::new(&gpu, settings(250, L / 25.0));
    let indices = render_indices(&gpu, &renderer, &scene, scene.len() as u32);
    let writer = FrameWriter::new(&again, 2, pal());
    writer.submit(7, 250, 250, indices.clone()).unwrap();
    writer.finish().unwrap();
    let img = image::open(FrameWriter::frame_path(&again, 7)).unwrap().to_rgba8();
    assert!(img.as_raw() == &pal().to_rgba(&indices));

    // A wrong buffer length is an error, not a panic.
    let writer = FrameWriter::new(&again, 1, pal());
    let e = writer.submit(8, 10, 10, vec![0; 99]).unwrap_err();
    assert!(format!("{e:#}").contains("10×10"), "{e:#}");
    assert_eq!(writer.finish().unwrap(), 0);
}

#[test]
fn frame_writer_reports_a_removed_folder() {
    let dir = Scratch::created("render-removed");
    std::fs::remove_dir(&dir).unwrap();
    let writer = FrameWriter::new(&dir, 2, pal());
    writer.submit(3, 8, 8, noise_frame(8, 8, 1)).unwrap();
    let e = format!("{:#}", writer.finish().unwrap_err());
    println!("removed folder: {e}");
    assert!(e.contains(&dir.join(".frame_00003.png.tmp").display().to_string()), "{e}");
    assert!(e.contains("os error"), "{e}");
    assert!(!dir.exists());
}

#[test]
fn frame_writer_reports_a_folder_under_a_file_and_submit_fails_early() {
    let base = Scratch::created("render-under-file");
    let file = base.join("plain-file");
    std::fs::write(&file, b"not a folder").unwrap();
    let dir = file.join("frames");
    let writer = FrameWriter::new(&dir, 2, pal());
    let start = Instant::now();
    let mut early = None;
    for i in 0..10_000 {
        match writer.submit(i, 16, 16, noise_frame(16, 16, i)) {
            Ok(()) => std::thread::sleep(std::time::Duration::from_millis(1)),
            Err(e) => {
                early = Some(format!("{e:#}"));
                break;
            }
        }
        assert!(start.elapsed().as_secs() < 30, "submit never reported the worker error");
    }
    let early = early.expect("submit never reported the worker error");
    println!("folder under a file: {early}");
    assert!(early.contains(&dir.display().to_string()) && early.contains("os error"), "{early}");
    let e = format!("{:#}", writer.finish().unwrap_err());
    assert!(e.contains("os error"), "{e}");
    assert_eq!(names(&base), ["plain-file"]);
}
