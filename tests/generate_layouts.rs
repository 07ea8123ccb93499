//! The generator's layouts on small scenes against analytic geometry: lattice labelling,
//! region volumes against exact areas, the dx/2 offset of every region's outer layer, the
//! relaxed quality, and the resolution of the tube wall and slits at dx = 1 mm.

use blastsph::config::{Config, LayoutMethod};
use blastsph::generation::{generate, metrics, Metrics};
use blastsph::layout::Layout;
use blastsph::parallel::Serial;
use std::f64::consts::PI;
use std::path::PathBuf;

/// A 120 mm block with one 48 mm shaped-charge hole (24 mm core, 8 mm wall, 4 mm slits
/// along ±x, air gap), or the same hole left empty.
fn scene(spacing: &str, charge: &str) -> Config {
    let text = format!(
        r#"
[scene]
name = "test"
materials = "materials.toml"
[domain]
lo = ["-60 mm", "-60 mm"]
hi = ["60 mm", "60 mm"]
[particles]
spacing = "{spacing}"
[charge]
explosive_diameter = "24 mm"
tube_wall = "8 mm"
slit_width = "4 mm"
[fill]
rock = "granite"
tube = "pvc"
explosive = "emulsion"
gap = "air"
[[holes]]
centre = ["0 mm", "0 mm"]
diameter = "48 mm"
charge = "{charge}"
"#
    );
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("configs/test_scene.toml");
    Config::from_text(&text, &path).unwrap()
}

fn layout(config: &Config, method: LayoutMethod) -> (Layout, Metrics) {
    let (layout, report) = generate(&Serial, config, method).unwrap();
    let mut m = metrics(&Serial, config, &layout, &report.strips);
    m.record(&report);
    (layout, m)
}

/// ∫_{-a}^{a} sqrt(R² − y²) dy: the area of a disc of radius R within |y| < a.
fn chord_band(r: f64, a: f64) -> f64 {
    a * (r * r - a * a).sqrt() + r * r * (a / r).asin()
}

/// Analytic region areas of `scene(_, "shaped")` in region order: rock, explosive, tube, gap.
fn analytic_areas() -> [f64; 4] {
    let (re, rt, rh, a) = (0.012, 0.020, 0.024, 0.002);
    // each slit takes the annulus re..rt within |y| < a on one side; two sides
    let slits = 2.0 * (chord_band(rt, a) - chord_band(re, a));
    [
        0.12 * 0.12 - PI * rh * rh,
        PI * re * re,
        PI * (rt * rt - re * re) - slits,
        PI * (rh * rh - rt * rt) + slits,
    ]
}

#[test]
fn lattice_points_carry_the_region_that_contains_them() {
    let config = scene("2 mm", "empty");
    let (l, _) = layout(&config, LayoutMethod::Lattice);
    let dx = 0.002;
    for (p, &k) in l.x.iter().zip(&l.region) {
        assert_eq!(config.scene.region_at(*p), Some(k as usize));
        // the empty hole stays empty
        assert!(p[0].hypot(p[1]) >= 0.024);
    }
    // hex cell area sqrt(3)/2 dx²: the count matches the rock area to the boundary rows
    let expected = (0.12 * 0.12 - PI * 0.024f64.powi(2)) / (0.5 * 3f64.sqrt() * dx * dx);
    let perimeter_rows = (4.0 * 0.12 + 2.0 * PI * 0.024) / dx;
    assert!(
        (l.len() as f64 - expected).abs() < perimeter_rows,
        "{}",
        l.len()
    );
    let ids: std::collections::BTreeSet<u64> = l.id.iter().copied().collect();
    assert_eq!(ids.len(), l.len());
}

#[test]
fn region_volumes_add_up_to_the_analytic_areas() {
    let config = scene("2 mm", "shaped");
    for method in [LayoutMethod::Lattice, LayoutMethod::Adaptive] {
        let (l, _) = layout(&config, method);
        let exact = analytic_areas();
        for (k, area) in exact.iter().enumerate() {
            let sum: f64 = (0..l.len())
                .filter(|&i| l.region[i] as usize == k)
                .map(|i| l.volume[i])
                .sum();
            assert!(
                (sum - area).abs() / area < 5e-3,
                "{method:?} region {k}: {sum} vs {area}"
            );
        }
        // mass = rho0 V, with the material's density
        for i in 0..l.len() {
            let rho = config
                .density(&l.materials[l.material[i] as usize])
                .unwrap();
            assert_eq!(l.mass[i], rho * l.volume[i]);
        }
    }
}

#[test]
fn adaptive_outer_layers_sit_half_a_spacing_inside_every_surface() {
    let config = scene("2 mm", "shaped");
    let (l, m) = layout(&config, LayoutMethod::Adaptive);
    let dx = 0.002;
    assert!(m.converged, "relaxation did not converge");
    for (p, &k) in l.x.iter().zip(&l.region) {
        let d = config.scene.regions[k as usize].shape.distance(*p);
        assert!(d <= -0.5 * dx + 1e-6 * dx, "region {k} point {p:?} at {d}");
    }
    for r in &m.regions {
        assert!(r.outer_layer_particles > 10, "{}", r.name);
        assert!(
            (r.outer_distance_min_over_dx - 0.5).abs() < 1e-4
                && (r.outer_distance_max_over_dx - 0.5).abs() < 1e-4,
            "{}: outer layer at {}..{} dx",
            r.name,
            r.outer_distance_min_over_dx,
            r.outer_distance_max_over_dx
        );
    }
}

#[test]
fn relaxed_block_with_a_hole_is_regular() {
    // Rock around an empty hole, 120 dx across: a small block, where the surfaces disturb a
    // larger share of the interior than in the full scenes (whose figures are in
    // docs/generation.md); the bounds are the small block's measured values (2026-12-20,
    // `--nocapture` prints the present ones) with their margins: interior NN CV 0.0106
    // (bound 0.015, × 1.4), edge CV 0.0296 (0.035, × 1.2), minimum triangle quality 0.804
    // (0.75), mean 0.9965 (0.99), interior NN mean 0.9988 dx (within 1 %).
    let config = scene("1 mm", "empty");
    let (_, m) = layout(&config, LayoutMethod::Adaptive);
    eprintln!("{m:?}");
    assert!(m.converged);
    assert!(
        m.interior.nn_cv <= 0.015,
        "interior NN CV {}",
        m.interior.nn_cv
    );
    assert!(m.edge_cv <= 0.035, "edge CV {}", m.edge_cv);
    assert!(
        m.triangle_quality_min >= 0.75,
        "min quality {}",
        m.triangle_quality_min
    );
    assert!(m.triangle_quality_mean >= 0.99);
    assert!((m.interior.nn_mean_over_dx - 1.0).abs() < 0.01);
}

#[test]
fn tube_wall_and_both_slits_are_resolved_at_1_mm() {
    let config = scene("1 mm", "shaped");
    let (l, _) = layout(&config, LayoutMethod::Adaptive);
    let dx = 0.001;
    let tube = l.materials.iter().position(|m| m == "pvc").unwrap() as u16;
    let air = l.materials.iter().position(|m| m == "air").unwrap() as u16;
    // across the wall along +y and -y: the layers of tube particles near the ray
    for sign in [1.0, -1.0] {
        let mut radii: Vec<f64> = (0..l.len())
            .filter(|&i| l.material[i] == tube && l.x[i][0].abs() < 1.5 * dx)
            .filter(|&i| l.x[i][1] * sign > 0.0)
            .map(|i| l.x[i][0].hypot(l.x[i][1]))
            .collect();
        radii.sort_by(f64::total_cmp);
        let layers = 1 + radii.windows(2).filter(|w| w[1] - w[0] > 0.4 * dx).count();
        // an 8 mm wall at 1 mm holds 8 or 9 layers (at least 2 are required), the first and
        // last dx/2 inside the wall's surfaces
        assert!(
            (8..=9).contains(&layers),
            "{layers} layers across the wall: {radii:?}"
        );
        assert!((radii[0] - 0.0125).abs() < 1e-6 * dx);
        assert!((radii[radii.len() - 1] - 0.0195).abs() < 1e-6 * dx);
    }
    // both slits open: no tube particle inside a slit, and air particles in each
    for side in [1.0, -1.0] {
        let in_slit = |p: &[f64; 2]| {
            let r = p[0].hypot(p[1]);
            p[0] * side > 0.0 && p[1].abs() < 0.002 && (0.012..0.020).contains(&r)
        };
        let tube_inside = (0..l.len())
            .filter(|&i| l.material[i] == tube && in_slit(&l.x[i]))
            .count();
        let air_inside = (0..l.len())
            .filter(|&i| l.material[i] == air && in_slit(&l.x[i]))
            .count();
        assert_eq!(tube_inside, 0, "slit on side {side} has tube particles");
        // 4 rows of 8 mm: about 28 air particles (rows end dx/2 short of both ends)
        assert!(
            air_inside >= 20,
            "slit on side {side}: {air_inside} air particles"
        );
    }
}

#[test]
fn adaptive_beats_lattice_at_material_surfaces_at_1_mm() {
    let config = scene("1 mm", "shaped");
    let (_, a) = layout(&config, LayoutMethod::Adaptive);
    let (_, l) = layout(&config, LayoutMethod::Lattice);
    let (ab, lb) = (&a.boundary, &l.boundary);
    // the issue's target: at most a third of the lattice's boundary kernel-sum error
    assert!(
        ab.kernel_sum_err_max <= lb.kernel_sum_err_max / 3.0,
        "boundary kernel sum max {} vs lattice {}",
        ab.kernel_sum_err_max,
        lb.kernel_sum_err_max
    );
    // and for the rms and at the free surfaces too, with the volumes fitted to the kernel
    // sums (about 0.43 of the lattice's rms with the plain cells)
    let (af, lf) = (&a.free_surface, &l.free_surface);
    for (what, adaptive, lattice) in [
        ("boundary rms", ab.kernel_sum_err_rms, lb.kernel_sum_err_rms),
        ("free max", af.kernel_sum_err_max, lf.kernel_sum_err_max),
        ("free rms", af.kernel_sum_err_rms, lf.kernel_sum_err_rms),
    ] {
        assert!(
            adaptive <= lattice / 3.0,
            "{what}: kernel sum {adaptive} vs lattice {lattice}"
        );
    }
    assert!(ab.grad_consistency_max < lb.grad_consistency_max);
    assert!(ab.linear_grad_err_max < lb.linear_grad_err_max);
}
