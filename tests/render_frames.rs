//! The renderer on the real wgpu path beyond the square box: frames whose width is not
//! their height (the read-back size, discs where `FrameMapping` puts them, background
//! bars around a view of another aspect ratio), and solids drawn in the palette's grey
//! beneath the fluid, absent where none are set.

mod common;

use iisph::gpu::{util, Gpu};
use iisph::render::color::Colormap;
use iisph::render::mapping::FrameMapping;
use iisph::render::palette::{self, BACKGROUND, SOLID};
use iisph::render::{ParticleRenderer, RenderSettings, ViewRect};

/// One frame of discs at `pos` in the palette indices `colors`; the frame's palette indices.
fn draw(gpu: &Gpu, r: &ParticleRenderer, pos: &[[f32; 2]], colors: &[u32]) -> Vec<u8> {
    let pos_buf = util::storage_init(&gpu.device, "pos", bytemuck::cast_slice(pos));
    let colors = util::storage_init(&gpu.device, "colors", bytemuck::cast_slice(colors));
    let bind = r.bind_field(gpu, &pos_buf, &colors);
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    r.encode(&mut encoder, &bind, pos.len() as u32);
    gpu.queue.submit([encoder.finish()]);
    let frame = r.read_frame(gpu);
    let (w, h) = r.dimensions();
    assert_eq!(frame.len(), (w * h) as usize, "{w}×{h} palette indices");
    frame
}

fn at(frame: &[u8], width: u32, col: u32, row: u32) -> u8 {
    frame[(row * width + col) as usize]
}

/// The pixel whose centre is nearest to where `m` maps `world`.
fn pixel_of(m: &FrameMapping, world: [f32; 2]) -> (u32, u32) {
    let [x, y] = m.pixel(world);
    (x.floor() as u32, y.floor() as u32)
}

#[test]
fn non_square_frames_have_their_size_and_discs_land_where_the_mapping_says() {
    let gpu = common::gpu();
    let domain = ViewRect::from_size([4.0, 3.0]);
    // Viridis(0), index 1.
    let centres = [[0.5, 0.5], [3.5, 0.4], [2.0, 1.5], [0.3, 2.7], [3.7, 2.6]];
    let colors = [u32::from(palette::map_index(0.0)); 5];
    // The domain's own ratio, one wider (bars left and right) and one taller (bars above
    // and below).
    for (w, h) in [(400, 300), (300, 200), (120, 200)] {
        let s = RenderSettings { width: w, height: h, view: domain, disc_diameter: 0.2 };
        let r = ParticleRenderer::new(&gpu, s);
        assert_eq!(r.dimensions(), (w, h));
        let frame = draw(&gpu, &r, &centres, &colors);
        let m = FrameMapping::new(&s, gpu.limits.max_texture_dimension_2d);
        let radius_px = 0.1 * m.px_per_unit;
        assert!(radius_px >= 2.0, "{w}×{h}: discs of {radius_px} px");
        for c in centres {
            let (col, row) = pixel_of(&m, c);
            assert_eq!(
                at(&frame, w, col, row),
                palette::map_index(0.0),
                "{w}×{h}: disc at {c:?}, pixel ({col}, {row})"
            );
            // 1.5 radii to the right: background.
            let (col, row) = pixel_of(&m, [c[0] + 0.15, c[1]]);
            assert_eq!(at(&frame, w, col, row), BACKGROUND, "{w}×{h}: beside the disc at {c:?}");
        }
        // y up: the disc at y = 0.5 lies in the lower half, the one at y = 2.7 in the upper.
        assert!(pixel_of(&m, [0.5, 0.5]).1 > h / 2 && pixel_of(&m, [0.3, 2.7]).1 < h / 2);
        // The view's corners are the drawn area's corners: equal bars on the axis it does
        // not fill, none on the other.
        let [x0, y0] = m.pixel([0.0, 0.0]);
        let [x1, y1] = m.pixel([4.0, 3.0]);
        let (bar_x, bar_y) = (x0, y1);
        assert!((w as f32 - x1 - bar_x).abs() < 1e-3 && (h as f32 - y0 - bar_y).abs() < 1e-3, "{w}×{h}: centred");
        assert!(bar_x.abs() < 1e-3 || bar_y.abs() < 1e-3, "{w}×{h}: bars on one axis only");
        assert!(((x1 - x0) / (y0 - y1) - 4.0 / 3.0).abs() < 1e-4, "{w}×{h}: the view keeps its ratio");
        if bar_x >= 1.0 {
            let bar: Vec<u8> = (0..h).map(|row| at(&frame, w, 0, row)).collect();
            assert!(bar.iter().all(|&i| i == BACKGROUND), "{w}×{h}: the left bar is background");
        }
    }
}

#[test]
fn solids_are_grey_beneath_the_fluid() {
    let gpu = common::gpu();
    let view = ViewRect::from_size([2.0, 1.0]).covering([[-0.1, 0.5]], 0.1);
    let s = RenderSettings { width: 220, height: 100, view, disc_diameter: 0.2 };
    let m = FrameMapping::new(&s, gpu.limits.max_texture_dimension_2d);
    let solids = [[-0.1, 0.5], [1.0, 0.5], [1.1, 0.5]];
    // A fluid disc half over the solid at (1.1, 0.5), one on its own.
    let fluid = [[1.2, 0.5], [0.5, 0.5]];
    let plain = ParticleRenderer::new(&gpu, s);
    let mut walled = ParticleRenderer::new(&gpu, s);
    walled.set_solids(&gpu, &solids);
    for ts in [[1.0, 0.5], [0.25, 0.75]] {
        let want = ts.map(palette::map_index);
        let colors = want.map(u32::from);
        let frame = draw(&gpu, &walled, &fluid, &colors);
        let path = format!("colours {ts:?}");
        for c in [[-0.1, 0.5], [1.0, 0.5], [1.05, 0.55]] {
            let (col, row) = pixel_of(&m, c);
            assert_eq!(at(&frame, 220, col, row), SOLID, "{path}: the solid at {c:?}");
        }
        // The fluid is drawn over the solid it overlaps.
        for (c, want) in fluid.iter().zip(want) {
            let (col, row) = pixel_of(&m, *c);
            assert_eq!(at(&frame, 220, col, row), want, "{path}: the fluid at {c:?}");
        }
        let (col, row) = pixel_of(&m, [1.15, 0.5]);
        assert_eq!(at(&frame, 220, col, row), want[0], "{path}: fluid over the solid");
        // Without solids the same fluid gives the same pixels but no grey anywhere.
        let bare = draw(&gpu, &plain, &fluid, &colors);
        assert!(!bare.contains(&SOLID), "{path}: grey without solids");
        let differ = frame.iter().zip(&bare).filter(|(a, b)| a != b).count();
        let grey = frame.iter().filter(|&&i| i == SOLID).count();
        assert_eq!(differ, grey, "{path}: the solids change only their own pixels");
        assert!(grey > 100, "{path}: {grey} grey pixels");
    }
    // No solids set: the renderer's palette has no grey entry.
    assert_eq!(plain.palette(Colormap::Viridis), palette::Palette::new(Colormap::Viridis));
    let with = walled.palette(Colormap::Viridis);
    assert_eq!(with.rgb(SOLID), palette::SOLID_RGB);
    walled.set_solids(&gpu, &[]);
    assert!(!draw(&gpu, &walled, &fluid, &[1, 2]).contains(&SOLID), "set_solids(&[]) removes them");
}
