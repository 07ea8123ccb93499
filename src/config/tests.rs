use super::*;
use crate::geometry::Shape;
use std::path::Path;

fn configs() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/configs"))
}

/// single_hole.toml with its gap filled with air, so that every region kind is present.
fn single_hole_text() -> String {
    let text = std::fs::read_to_string(configs().join("single_hole.toml")).unwrap();
    assert!(text.contains("gap = \"void\""));
    text.replace("gap = \"void\"", "gap = \"air\"")
}

/// Parse a variant of single_hole.toml, resolving the materials file next to the shipped one.
fn parse(text: &str) -> Result<Config, Error> {
    Config::from_text(text, &configs().join("variant.toml"))
}

fn err(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("config was accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn shipped_configs_load() {
    for name in ["single_hole.toml", "presplit_3holes.toml", "tiny.toml"] {
        let c = Config::load(&configs().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!c.scene.regions.is_empty());
        for r in &c.scene.regions {
            assert!(c.density(&r.material).unwrap() > 0.0, "{name}: {}", r.name);
        }
    }
}

#[test]
fn single_hole_resolves_to_si_and_regions() {
    let c = parse(&single_hole_text()).unwrap();
    let s = &c.scene;
    assert_eq!(s.domain, ([-0.25, -0.25], [0.25, 0.25]));
    assert!((s.holes[0].radius - 0.024).abs() < 1e-15);
    assert!((s.explosive_radius - 0.012).abs() < 1e-15);
    assert!((s.tube_radius - 0.020).abs() < 1e-15);
    assert!((s.particles.spacing - 1e-3).abs() < 1e-18);
    assert!((c.run.end_time - 7e-4).abs() < 1e-18);
    let names: Vec<&str> = s.regions.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["rock", "explosive[0]", "tube[0]", "gap[0]"]);
    // Points in each region land where the geometry says.
    assert_eq!(s.region_at([0.1, 0.1]), Some(0));
    assert_eq!(s.region_at([0.0, 0.0]), Some(1));
    assert_eq!(s.region_at([0.0, 0.016]), Some(2)); // tube wall, perpendicular to the slits
    assert_eq!(s.region_at([0.016, 0.0]), Some(3)); // inside a slit: air
    assert_eq!(s.region_at([0.0, 0.022]), Some(3)); // gap between tube and hole wall
    assert_eq!(s.region_at([0.3, 0.0]), None);
}

#[test]
fn regions_tile_the_domain_without_overlap() {
    let c = parse(&single_hole_text()).unwrap();
    let s = &c.scene;
    // Total area of the regions = domain area (gap is air here, so nothing is void).
    let res = 2e-5;
    let total: f64 = s.regions.iter().map(|r| r.shape.area(res)).sum();
    assert!((total - 0.25).abs() / 0.25 < 1e-5, "{total}");
    // Tube area against the analytic annulus minus two slit bands.
    let (re, rt, w) = (0.012f64, 0.020f64, 0.004f64);
    let band = |r: f64| {
        // area of the disc of radius r within |y| < w/2
        let y = w / 2.0;
        2.0 * (y * (r * r - y * y).sqrt() + r * r * (y / r).asin())
    };
    let tube_exact = std::f64::consts::PI * (rt * rt - re * re) - (band(rt) - band(re));
    let tube = s
        .regions
        .iter()
        .find(|r| r.kind == RegionKind::Tube)
        .unwrap();
    let a = tube.shape.area(1e-6);
    assert!(
        (a - tube_exact).abs() / tube_exact < 1e-4,
        "{a} vs {tube_exact}"
    );
}

#[test]
fn rejects_unknown_keys() {
    let e = err(&single_hole_text().replace("slit_width", "slot_width"));
    assert!(e.contains("slot_width"), "{e}");
    let e = err(&single_hole_text().replace("cfl = 0.3", "cfl = 0.3\ncourant = 0.2"));
    assert!(e.contains("courant"), "{e}");
}

#[test]
fn rejects_missing_values() {
    let e = err(&single_hole_text().replace("diameter = \"48 mm\"\n", ""));
    assert!(e.contains("diameter"), "{e}");
}

#[test]
fn rejects_nan_negative_and_wrong_units() {
    let e = err(&single_hole_text().replace("spacing = \"1 mm\"", "spacing = nan"));
    assert!(e.contains("particles.spacing"), "{e}");
    let e = err(&single_hole_text().replace("spacing = \"1 mm\"", "spacing = \"-1 mm\""));
    assert!(
        e.contains("particles.spacing") && e.contains("-1 mm") && e.contains("positive"),
        "{e}"
    );
    let e = err(&single_hole_text().replace("diameter = \"48 mm\"", "diameter = \"48 GPa\""));
    assert!(
        e.contains("holes[0].diameter") && e.contains("pressure"),
        "{e}"
    );
    let e = err(&single_hole_text().replace("tube_wall = \"8 mm\"", "tube_wall = \"0 mm\""));
    assert!(e.contains("charge.tube_wall"), "{e}");
}

#[test]
fn rejects_holes_outside_the_domain_or_overlapping() {
    let e = err(&single_hole_text().replace(
        "centre = [\"0 mm\", \"0 mm\"]",
        "centre = [\"240 mm\", \"0 mm\"]",
    ));
    assert!(
        e.contains("holes[0].centre") && e.contains("leaves the domain"),
        "{e}"
    );
    let two = single_hole_text().replace(
        "[run]",
        "[[holes]]\ncentre = [\"30 mm\", \"0 mm\"]\ndiameter = \"48 mm\"\ncharge = \"empty\"\n\n[run]",
    );
    let e = err(&two);
    assert!(
        e.contains("holes[1]") && e.contains("overlaps holes[0]"),
        "{e}"
    );
}

#[test]
fn rejects_charges_that_do_not_fit() {
    let e = err(&single_hole_text().replace("tube_wall = \"8 mm\"", "tube_wall = \"13 mm\""));
    assert!(
        e.contains("charge.tube_wall") && e.contains("does not fit"),
        "{e}"
    );
    let e = err(&single_hole_text().replace("slit_width = \"4 mm\"", "slit_width = \"30 mm\""));
    assert!(
        e.contains("charge.slit_width") && e.contains("24.0000 mm"),
        "{e}"
    );
}

#[test]
fn rejects_spacing_too_coarse_and_says_what_fits() {
    let e = err(&single_hole_text().replace("spacing = \"1 mm\"", "spacing = \"3 mm\""));
    // The 4 mm gap and 4 mm slits hold one 3 mm particle; 2 mm would do.
    assert!(
        e.contains("particles.spacing") && e.contains("1 particle") && e.contains("2.0000 mm"),
        "{e}"
    );
    // With a void gap the 8 mm tube wall is the thinnest feature: 3 mm puts 2 across.
    let void = single_hole_text()
        .replace("gap = \"air\"", "gap = \"void\"")
        .replace("spacing = \"1 mm\"", "spacing = \"3 mm\"");
    let c = parse(&void).unwrap();
    assert!(c.scene.regions.iter().all(|r| r.kind != RegionKind::Gap));
}

#[test]
fn rejects_undefined_materials_and_bad_run_options() {
    let e = err(&single_hole_text().replace("rock = \"granite\"", "rock = \"basalt\""));
    assert!(e.contains("fill.rock") && e.contains("basalt"), "{e}");
    let e = err(&single_hole_text().replace("kernel = \"cubic\"", "kernel = \"gaussian\""));
    assert!(e.contains("run.kernel") && e.contains("gaussian"), "{e}");
    let e = err(&single_hole_text().replace("\"100 mm\", \"0 mm\"", "\"900 mm\", \"0 mm\""));
    assert!(e.contains("run.gauges[0].at"), "{e}");
    let e = err(&single_hole_text().replace("side = \"top\"", "side = \"left\""));
    assert!(e.contains("given twice"), "{e}");
    let with =
        |extra: &str| single_hole_text().replace("cfl = 0.3", &format!("cfl = 0.3\n{extra}"));
    let e = err(&with("time_levels = 5"));
    assert!(
        e.contains("run.time_levels") && e.contains('5') && e.contains("0..=4"),
        "{e}"
    );
    let e = err(&with("time_levels = -1"));
    assert!(e.contains("run.time_levels"), "{e}");
    let e = err(&with("time_levels = 2\nxsph = 0.5"));
    assert!(
        e.contains("run.time_levels") && e.contains("run.xsph"),
        "{e}"
    );
    assert_eq!(parse(&with("time_levels = 3")).unwrap().run.time_levels, 3);
}

#[test]
fn fluid_h_follows_the_density_up_to_a_cap_unless_fixed() {
    let with = |extra: &str| {
        single_hole_text().replace(
            "kernel = \"cubic\"",
            &format!("kernel = \"cubic\"\n{extra}"),
        )
    };
    let c = parse(&single_hole_text()).unwrap();
    let base = c.run.sph.h_over_dx * c.scene.particles.spacing;
    let density = c.run.fluid_h.unwrap();
    assert!((density.h_max - 8.0 * base).abs() < 1e-15 * base && !density.grow_only);
    assert_eq!(
        c.run.fluid_h,
        parse(&with("fluid_h = \"density\"")).unwrap().run.fluid_h
    );
    assert_eq!(
        parse(&with("fluid_h = \"fixed\"")).unwrap().run.fluid_h,
        None
    );
    let e = parse(&with("fluid_h = \"expand\"")).unwrap().run.fluid_h;
    assert_eq!(
        e,
        Some(crate::config::FluidH {
            grow_only: true,
            ..density
        })
    );
    let c = parse(&with("fluid_h = \"density\"\nfluid_h_max_ratio = 4")).unwrap();
    assert!((c.run.fluid_h.unwrap().h_max - 4.0 * base).abs() < 1e-15 * base);
    let e = err(&with("fluid_h = \"grow\""));
    assert!(e.contains("run.fluid_h") && e.contains("grow"), "{e}");
    let e = err(&with("fluid_h = \"density\"\nfluid_h_max_ratio = 0.5"));
    assert!(
        e.contains("run.fluid_h_max_ratio") && e.contains("0.5"),
        "{e}"
    );
    let e = err(&with("fluid_h = \"fixed\"\nfluid_h_max_ratio = 4"));
    assert!(
        e.contains("run.fluid_h_max_ratio") && e.contains("density"),
        "{e}"
    );
}

#[test]
fn empty_rock_scene_needs_no_charge() {
    let text = r#"
[scene]
name = "strip"
no_charge = true
[domain]
lo = ["0 m", "0 m"]
hi = ["1 m", "0.05 m"]
[particles]
spacing = "5 mm"
[fill]
rock = "steel"
[materials.steel]
model = "elastic"
density = "7800 kg/m^3"
youngs_modulus = "200 GPa"
poisson_ratio = 0.3
"#;
    let c = parse(text).unwrap();
    assert_eq!(c.scene.regions.len(), 1);
    assert!(matches!(c.scene.regions[0].shape, Shape::Rect { .. }));
    assert_eq!(c.density("steel").unwrap(), 7800.0);
}

#[test]
fn output_compression_is_a_deflate_level() {
    let base = single_hole_text();
    assert_eq!(parse(&base).unwrap().output.compression, None);
    let c = parse(&format!("{base}\n[output]\ncompression = 4\n")).unwrap();
    assert_eq!(c.output.compression, Some(4));
    let c = parse(&format!("{base}\n[output]\ncompression = 0\n")).unwrap();
    assert_eq!(c.output.compression, None);
    let e = err(&format!("{base}\n[output]\ncompression = 12\n"));
    assert!(e.contains("output.compression") && e.contains("12"), "{e}");
    let e = err(&format!("{base}\n[output]\ncompresion = 1\n"));
    assert!(e.contains("compresion"), "{e}");
    let e = err(&format!("{base}\n[output]\ncompression = \"gzip\"\n"));
    assert!(e.contains("compression"), "{e}");
}

#[test]
fn the_coarse_spacing_suggestion_fits_every_region() {
    let text = single_hole_text();
    for coarse in ["20 mm", "18 mm", "12 mm", "4 mm", "3 mm"] {
        let e = err(&text.replace("spacing = \"1 mm\"", &format!("spacing = \"{coarse}\"")));
        let at_most = e.split("a spacing of at most ").nth(1).expect(&e);
        let suggested = at_most.split(" puts").next().unwrap();
        let fine = text.replace("spacing = \"1 mm\"", &format!("spacing = \"{suggested}\""));
        parse(&fine).unwrap_or_else(|e| panic!("{coarse} suggested {suggested}: {e}"));
    }
}

#[test]
fn an_empty_hole_list_needs_no_charge_stated() {
    let text = single_hole_text();
    let start = text.find("[[holes]]").unwrap();
    let end = start + text[start..].find("[run]").unwrap();
    let bare = format!("{}{}", &text[..start], &text[end..]);
    let e = err(&bare);
    assert!(e.contains("holes") && e.contains("scene.no_charge"), "{e}");
    let stated = bare.replacen("[scene]\n", "[scene]\nno_charge = true\n", 1);
    assert!(parse(&stated).unwrap().scene.holes.is_empty());
    let charged = text.replacen("[scene]\n", "[scene]\nno_charge = true\n", 1);
    let e = err(&charged);
    assert!(e.contains("holes[0].charge") && e.contains("shaped"), "{e}");
}

#[test]
fn materials_are_checked_when_the_config_loads() {
    let text = single_hole_text();
    let bad = [
        ("[materials.granite]\nd2 = -0.5", "d2"),
        ("[materials.pvc]\nyoungs_modulus = \"43 GPa\"", "pvc"),
        (
            "[materials.emulsion]\ndetonation_velocity = \"0 m/s\"",
            "detonation_velocity",
        ),
    ];
    for (edit, field) in bad {
        let (table, key) = edit.split_once('\n').unwrap();
        let (name, _) = table
            .trim_matches(['[', ']'])
            .split_once('.')
            .map(|(_, n)| (n, ()))
            .unwrap();
        // Override one key of the shipped material inline.
        let base: toml::Table =
            toml::from_str(&std::fs::read_to_string(configs().join("materials.toml")).unwrap())
                .unwrap();
        let mut m = base[name].as_table().unwrap().clone();
        let (k, v) = key.split_once(" = ").unwrap();
        let v: toml::Value =
            toml::from_str::<toml::Table>(&format!("x = {v}")).unwrap()["x"].clone();
        m.insert(k.to_string(), v);
        let inline = format!(
            "{text}\n[materials.{name}]\n{}",
            toml::to_string(&m).unwrap()
        );
        let e = err(&inline);
        assert!(e.contains(field), "{edit}: {e}");
    }
}

/// A notched hole: the notches along the shaped axis are open (gap material), the rock
/// beside them stays rock, and a notch given by half is an error naming the missing key.
#[test]
fn notches_open_the_wall_along_the_axis() {
    let notched = single_hole_text().replace(
        "direction = \"0 deg\"",
        "direction = \"0 deg\"\nnotch_depth = \"8 mm\"\nnotch_width = \"4 mm\"",
    );
    let c = parse(&notched).unwrap();
    let s = &c.scene;
    let gap = s.regions.iter().position(|r| r.name == "gap[0]").unwrap();
    assert_eq!(s.region_at([0.030, 0.0]), Some(gap)); // 6 mm into the notch
    assert_eq!(s.region_at([-0.031, 0.0]), Some(gap)); // the other side
    assert_eq!(s.region_at([0.033, 0.0]), Some(0)); // beyond its 8 mm depth
    assert_eq!(s.region_at([0.030, 0.003]), Some(0)); // beside its 4 mm width
    assert_eq!(s.region_at([0.0, 0.030]), Some(0)); // across the axis
    let half = single_hole_text().replace(
        "direction = \"0 deg\"",
        "direction = \"0 deg\"\nnotch_depth = \"8 mm\"",
    );
    let e = err(&half);
    assert!(
        e.contains("holes[0].notch_width") && e.contains("notch_depth"),
        "{e}"
    );
    let wide = notched.replace("notch_width = \"4 mm\"", "notch_width = \"50 mm\"");
    let e = err(&wide);
    assert!(
        e.contains("holes[0].notch_width") && e.contains("50.0000 mm"),
        "{e}"
    );
}

#[test]
fn grading_is_read_for_both_methods_and_checked_at_the_walls() {
    let graded = single_hole_text().replace(
        "lattice = \"hex\"",
        "lattice = \"hex\"\n[particles.grading]\nwall_spacing = \"0.5 mm\"",
    );
    let c = parse(&graded).unwrap();
    assert_eq!(c.scene.particles.method, LayoutMethod::Adaptive);
    assert!(c.scene.particles.grading.is_some());
    let lattice = graded.replace("method = \"adaptive\"", "method = \"lattice\"");
    let c = parse(&lattice).unwrap();
    assert_eq!(
        c.scene.particles.grading.as_ref().unwrap().wall_spacing,
        0.5e-3
    );
    // The air gap is 4 mm: 2 mm at the wall fits 2 across, 4 mm (and no finer base) does not.
    let coarse = lattice
        .replace("spacing = \"1 mm\"", "spacing = \"8 mm\"")
        .replace("wall_spacing = \"0.5 mm\"", "wall_spacing = \"4 mm\"");
    let e = err(&coarse);
    assert!(
        e.contains("particles.grading.wall_spacing") && e.contains("too coarse"),
        "{e}"
    );
    let unknown = lattice.replace(
        "wall_spacing = \"0.5 mm\"",
        "wall_spacing = \"0.5 mm\"\nratio = 2",
    );
    assert!(err(&unknown).contains("ratio"));
}

/// The errors a caller may act on carry their data: the file, the TOML error, the material.
#[test]
fn config_errors_are_typed() {
    let missing = configs().join("no_such_config.toml");
    match Config::load(&missing) {
        Err(Error::ConfigRead { path, source }) => {
            assert_eq!(path, missing);
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
        other => panic!("{other:?}"),
    }
    let bad = single_hole_text().replace("[particles]", "[particles]\nspacingg = 1");
    match parse(&bad) {
        Err(e @ Error::ConfigSyntax { .. }) => assert!(e.to_string().contains("spacingg"), "{e}"),
        other => panic!("{other:?}"),
    }
    let c = parse(&single_hole_text()).unwrap();
    match c.density("unobtainium") {
        Err(Error::UnknownMaterial(name)) => assert_eq!(name, "unobtainium"),
        other => panic!("{other:?}"),
    }
}
