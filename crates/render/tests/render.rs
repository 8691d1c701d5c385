//! The renderer draws a small fixed scene offscreen (on whatever adapter wgpu finds: a GPU,
//! or Mesa's llvmpipe/lavapipe) and the image is compared with a committed reference, as
//! wgpu's and egui's image tests do.
//!
//! Tolerance: software and hardware rasterisers differ at antialiased edges, so a pixel
//! counts as different when a channel is off by more than 24 of 255, and at most 0.5 % of
//! the pixels may differ; the mean absolute difference must stay under 1.5 of 255.
//! `UPDATE_REFERENCE=1 cargo test --release --test render` rewrites the reference.

use sediment_mps_render::scene::{Anchor, BLACK, Scene, WHITE, viridis};
use sediment_mps_render::{Gpu, OFFSCREEN_FORMAT, Renderer};

fn fixed_scene() -> Scene {
    let mut s = Scene::new(240, 160, WHITE);
    s.rect_under([10.0, 10.0], [230.0, 60.0], [0.75, 0.85, 1.0, 1.0]);
    for i in 0..10 {
        s.disc([20.0 + 22.0 * i as f32, 40.0], 8.0, viridis(i as f32 / 9.0));
    }
    s.disc([120.0, 100.0], 20.0, [0.55, 0.35, 0.17, 1.0]);
    s.line([10.0, 140.0], [110.0, 140.0], 3.0, BLACK);
    s.arrow(
        [140.0, 140.0],
        [220.0, 110.0],
        2.0,
        10.0,
        [0.8, 0.1, 0.1, 1.0],
    );
    s.text([120.0, 80.0], 20.0, BLACK, Anchor::Center, "A′ 10 cm");
    s
}

#[test]
fn the_fixed_scene_matches_the_reference_image() {
    let gpu = Gpu::headless().expect("an adapter (llvmpipe is enough)");
    let renderer = Renderer::new(&gpu, OFFSCREEN_FORMAT);
    let image = renderer.render_to_image(&gpu, &fixed_scene()).unwrap();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/reference/fixed-scene.png"
    );
    if std::env::var_os("UPDATE_REFERENCE").is_some() {
        image.save(path).unwrap();
    }
    let reference = image::open(path)
        .expect("tests/reference/fixed-scene.png")
        .to_rgba8();
    assert_eq!(reference.dimensions(), image.dimensions());
    let (mut differing, mut total_diff) = (0usize, 0u64);
    for (a, b) in image.pixels().zip(reference.pixels()) {
        let d =
            a.0.iter()
                .zip(b.0.iter())
                .map(|(x, y)| (*x as i32 - *y as i32).unsigned_abs())
                .max()
                .unwrap();
        total_diff +=
            a.0.iter()
                .zip(b.0.iter())
                .map(|(x, y)| (*x as i32 - *y as i32).unsigned_abs() as u64)
                .sum::<u64>();
        if d > 24 {
            differing += 1;
        }
    }
    let n = (image.width() * image.height()) as usize;
    let out = std::env::temp_dir().join("sediment-mps-fixed-scene.png");
    image.save(&out).unwrap();
    let mean = total_diff as f64 / (4 * n) as f64;
    assert!(
        differing * 200 <= n && mean < 1.5,
        "{differing} of {n} pixels differ, mean difference {mean:.2}; this render is at {}",
        out.display()
    );
}

#[test]
fn the_scene_is_actually_drawn() {
    // Independent of the reference: the disc's centre has its colour, the background is white.
    let gpu = Gpu::headless().unwrap();
    let renderer = Renderer::new(&gpu, OFFSCREEN_FORMAT);
    let image = renderer.render_to_image(&gpu, &fixed_scene()).unwrap();
    let c = image.get_pixel(120, 105).0;
    assert!(
        (c[0] as i32 - 140).abs() <= 2
            && (c[1] as i32 - 89).abs() <= 2
            && (c[2] as i32 - 43).abs() <= 2,
        "{c:?}"
    );
    assert_eq!(image.get_pixel(2, 2).0, [255, 255, 255, 255]);
    // The text left ink between its baseline and cap height.
    let ink = (100..140)
        .flat_map(|x| (62..82).map(move |y| (x, y)))
        .filter(|&(x, y)| image.get_pixel(x, y).0[0] < 100)
        .count();
    assert!(ink > 30, "no text drawn ({ink} dark pixels)");
}

#[test]
fn a_sphere_sprite_is_lit_by_lamberts_law_from_the_upper_left() {
    // One grey sphere of radius 40 px on black. The shader's light: direction
    // (−0.45, 0.6, 0.66) normalised, ambient 0.35, diffuse 0.65, highlight 0.25 n·h^24.
    let mut s = Scene::new(120, 120, [0.0, 0.0, 0.0, 1.0]);
    s.sphere([60.0, 60.0], 40.0, [0.5, 0.5, 0.5, 1.0]);
    let gpu = Gpu::headless().unwrap();
    let renderer = Renderer::new(&gpu, OFFSCREEN_FORMAT);
    let image = renderer.render_to_image(&gpu, &s).unwrap();
    let l = {
        let v = [-0.45f64, 0.6, 0.66];
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|c| c / n)
    };
    let expected = |n: [f64; 3]| {
        let diffuse = (n[0] * l[0] + n[1] * l[1] + n[2] * l[2]).max(0.0);
        let h = [l[0], l[1], l[2] + 1.0];
        let hn = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        let nh = ((n[0] * h[0] + n[1] * h[1] + n[2] * h[2]) / hn).max(0.0);
        255.0 * (0.5 * (0.35 + 0.65 * diffuse) + 0.25 * nh.powi(24)).min(1.0)
    };
    // At the centre the normal faces the viewer; 20 px right of it, n = (0.5, 0, 0.866);
    // 20 px up and left, n = (−0.354, 0.354, 0.866). Tolerance: 3 of 255 (8-bit rounding
    // and the pixel centre half a pixel off the sample point).
    for (px, n) in [
        ((60, 60), [0.0, 0.0, 1.0]),
        ((80, 60), [0.5, 0.0, 0.75f64.sqrt()]),
        ((46, 46), [-0.35, 0.35, (1.0f64 - 2.0 * 0.35 * 0.35).sqrt()]),
    ] {
        let got = image.get_pixel(px.0, px.1).0[0] as f64;
        assert!(
            (got - expected(n)).abs() <= 3.0,
            "pixel {px:?}: {got} against {:.1}",
            expected(n)
        );
    }
    // Outside the disc: the background.
    assert_eq!(image.get_pixel(60, 5).0, [0, 0, 0, 255]);
}
