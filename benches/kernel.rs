//! Criterion benchmarks of the Rust kernel alone (no Python): `cargo bench`.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use photomoments::luminance::Stencil;
use photomoments::luminance_matrix as luminance;
use photomoments::solve::solve_square;
use photomoments::{features, interaction_matrix, FeatureSet, Geometry, GradientTerm, ImageView, MomentEngine};
use std::hint::black_box;

fn geometry(width: usize, height: usize) -> Geometry {
    let f = 800.0 * width as f64 / 640.0;
    Geometry {
        width,
        height,
        px: f,
        py: f,
        u0: width as f64 / 2.0,
        v0: height as f64 / 2.0,
    }
}

fn radial_map(g: &Geometry, a: f64) -> Vec<f64> {
    (0..g.height)
        .flat_map(|r| {
            (0..g.width).map(move |c| {
                let x = (c as f64 - g.u0) / g.px;
                let y = (r as f64 - g.v0) / g.py;
                (-a * (x * x + y * y).powi(2)).exp()
            })
        })
        .collect()
}

fn image_u8(g: &Geometry) -> Vec<u8> {
    (0..g.width * g.height).map(|k| ((k * 7919) % 251) as u8).collect()
}

fn moments(c: &mut Criterion) {
    let mut group = c.benchmark_group("moments");
    for &(w, h) in &[(640usize, 480usize), (1920, 1080)] {
        let g = geometry(w, h);
        let img = image_u8(&g);
        let imgf: Vec<f32> = img.iter().map(|&v| v as f32).collect();
        group.throughput(Throughput::Elements((w * h) as u64));
        for order in [3usize, 8] {
            for (wname, weight) in [("uniform", None), ("radial", Some(radial_map(&g, 650.0)))] {
                let e = MomentEngine::new(g, order, weight).unwrap();
                let id = format!("{w}x{h}/order{order}/{wname}");
                group.bench_function(BenchmarkId::new("u8", &id), |b| {
                    b.iter(|| {
                        e.moments(ImageView::from_slice(black_box(&img), h, w).unwrap())
                            .unwrap()
                    })
                });
                group.bench_function(BenchmarkId::new("f32", &id), |b| {
                    b.iter(|| {
                        e.moments(ImageView::from_slice(black_box(&imgf), h, w).unwrap())
                            .unwrap()
                    })
                });
            }
        }
    }
    group.finish();
}

fn interaction(c: &mut Criterion) {
    let g = geometry(640, 480);
    let e = MomentEngine::new(g, 8, Some(radial_map(&g, 650.0))).unwrap();
    let m = e
        .moments(ImageView::from_slice(&image_u8(&g), 480, 640).unwrap())
        .unwrap();
    let a = 650.0;
    let radial = [
        GradientTerm { i: 4, j: 0, c: a },
        GradientTerm { i: 2, j: 2, c: 2.0 * a },
        GradientTerm { i: 0, j: 4, c: a },
    ];
    c.bench_function("interaction_matrix/order3/radial", |b| {
        b.iter(|| interaction_matrix(black_box(&m), 9, 3, [0.0, 0.0, 1.0], &radial).unwrap())
    });
    // docs/visp.md's row: L of the ten m_pq, p + q <= 3, uniform weight (moments to order 4),
    // ViSP's vpMomentBasic + vpFeatureMomentBasic; a tilted plane, as the peer's.
    let e4 = MomentEngine::new(g, 4, None).unwrap();
    let m4 = e4
        .moments(ImageView::from_slice(&image_u8(&g), 480, 640).unwrap())
        .unwrap();
    c.bench_function("interaction_matrix/order3/uniform", |b| {
        b.iter(|| interaction_matrix(black_box(&m4), 5, 3, [0.1, -0.2, 1.5], &[]).unwrap())
    });
}

/// docs/visp.md's row: L_I (N x 6) of a 640x480 image, border 10, Z = 1, one thread (the
/// pool of `RAYON_NUM_THREADS=1`), against ViSP's vpFeatureLuminance buildFrom + interaction.
fn luminance(c: &mut Criterion) {
    let g = geometry(640, 480);
    let img = image_u8(&g);
    let border = 10;
    let n = luminance::interaction_len(&g, border, Stencil::FivePoint).unwrap();
    let mut out = vec![0.0; n];
    c.bench_function("luminance/interaction_of_image/640x480", |b| {
        b.iter(|| {
            let view = ImageView::from_slice(black_box(&img), 480, 640).unwrap();
            luminance::interaction_of_image(&g, view, [0.0, 0.0, 1.0], border, Stencil::FivePoint, &mut out).unwrap()
        })
    });
}

/// The control law's square solve and the features with their Jacobian: the small algebra of
/// a step (the README's "why nalgebra" line is measured here).
fn control_algebra(c: &mut Criterion) {
    let mut group = c.benchmark_group("control_algebra");
    for k in [4usize, 6] {
        // U(0, 1) + I, as benches/test_bench_servo.py's part: well conditioned.
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let l: Vec<f64> = (0..k * k)
            .map(|i| next() + if i / k == i % k { 1.0 } else { 0.0 })
            .collect();
        let e = vec![1.0; k];
        group.bench_function(BenchmarkId::new("solve_square", k), |b| {
            b.iter(|| solve_square(black_box(&l), k, black_box(&e), 1.0, 1e12).unwrap())
        });
    }
    let g = geometry(640, 480);
    let eng = MomentEngine::new(g, 3, Some(radial_map(&g, 650.0))).unwrap();
    let m = eng
        .moments(ImageView::from_slice(&image_u8(&g), 480, 640).unwrap())
        .unwrap();
    let dim = 4;
    for (name, set) in [("scara", FeatureSet::Scara), ("six_dof", FeatureSet::SixDof)] {
        group.bench_function(BenchmarkId::new("features", name), |b| {
            b.iter(|| features(black_box(&m), dim, set, 1.1 * m[0], 1.0).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, moments, interaction, luminance, control_algebra);
criterion_main!(benches);
