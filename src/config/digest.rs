//! What a layout or run file was made from: the scene's geometry, its materials and its
//! spacing as canonical `key = value` lines (SI values, exact), stored in the file with a
//! digest of them. A file read with another scene is refused, naming what differs.

use super::Config;
use crate::Error;

/// The scene record of `config`: one `key = value` line per item, in a fixed order.
pub fn scene_record(config: &Config) -> String {
    let s = &config.scene;
    let mut lines = vec![
        format!("domain.lo = {:?} m", s.domain.0),
        format!("domain.hi = {:?} m", s.domain.1),
        format!(
            "charge = explosive radius {:?} m, tube radius {:?} m, slit width {:?} m",
            s.explosive_radius, s.tube_radius, s.slit_width
        ),
    ];
    for (i, h) in s.holes.iter().enumerate() {
        lines.push(format!(
            "holes[{i}] = centre {:?} m, radius {:?} m, charge {:?}, direction {:?} rad, \
             delay {:?} s, detonation {:?} m, notch (depth, width) {:?} m",
            h.centre, h.radius, h.charge, h.direction, h.delay, h.detonation_points, h.notch
        ));
    }
    for r in &s.regions {
        lines.push(format!("fill.{} = {}", r.name, r.material));
    }
    // One line per material key, so that a mismatch names the key.
    for (name, table) in &config.materials {
        for (key, value) in table {
            lines.push(format!("materials.{name}.{key} = {value}"));
        }
    }
    lines.push(format!("particles.spacing = {:?} m", s.particles.spacing));
    lines.push(format!(
        "particles.realisation = {}",
        s.particles.realisation
    ));
    if let Some(g) = &s.particles.grading {
        lines.push(format!(
            "particles.grading = wall spacing {:?} m, growth {:?}, bands {:?}, relaxed transitions {}",
            g.wall_spacing, g.growth, g.bands, g.relax_transitions
        ));
    }
    lines.join("\n")
}

/// FNV-1a (64 bit) of `text`, as 16 hex digits.
pub fn digest(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Refuse a file whose stored scene record (`stored`, empty if the file has none) is not the
/// one of `config`: the error names `what` (e.g. "layout tiny.h5") and the items that differ,
/// with both values of the first.
pub fn check_scene(stored: &str, config: &Config, what: &str) -> Result<(), Error> {
    let mine = scene_record(config);
    if digest(stored) == digest(&mine) && stored == mine {
        return Ok(());
    }
    let mismatch = |differ| Error::SceneMismatch {
        what: what.to_string(),
        config: config.path.clone(),
        differ,
    };
    if stored.is_empty() {
        return Err(mismatch(Vec::new()));
    }
    let split = |text: &str| -> Vec<(String, String)> {
        text.lines()
            .map(|l| match l.split_once(" = ") {
                Some((k, v)) => (k.to_string(), v.to_string()),
                None => (l.to_string(), String::new()),
            })
            .collect()
    };
    let (theirs, ours) = (split(stored), split(&mine));
    let value = |list: &[(String, String)], key: &str| {
        list.iter()
            .find(|(k, _)| k == key)
            .map_or("(none)".to_string(), |(_, v)| v.clone())
    };
    let mut keys: Vec<&str> = Vec::new();
    for (k, _) in theirs.iter().chain(&ours) {
        if !keys.contains(&k.as_str()) && value(&theirs, k) != value(&ours, k) {
            keys.push(k);
        }
    }
    if keys.is_empty() {
        keys.push("scene");
    }
    Err(mismatch(
        keys.iter()
            .map(|k| (k.to_string(), value(&theirs, k), value(&ours, k)))
            .collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn tiny(edit: impl Fn(String) -> String) -> Config {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/tiny.toml");
        let text = edit(std::fs::read_to_string(&path).unwrap());
        Config::from_text(&text, &path).unwrap()
    }

    #[test]
    fn the_same_scene_passes_and_a_moved_hole_is_named() {
        let a = tiny(|t| t);
        let record = scene_record(&a);
        assert_eq!(digest(&record), digest(&scene_record(&tiny(|t| t))));
        check_scene(&record, &a, "layout x.h5").unwrap();
        // Run settings are not part of the scene.
        let longer = tiny(|t| t.replace("end_time = \"0.05 ms\"", "end_time = \"1 ms\""));
        check_scene(&record, &longer, "layout x.h5").unwrap();
        let moved = tiny(|t| {
            t.replace(
                "centre = [\"0 mm\", \"0 mm\"]",
                "centre = [\"1 mm\", \"0 mm\"]",
            )
        });
        let e = check_scene(&record, &moved, "layout x.h5")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("layout x.h5") && e.contains("holes[0] differs"),
            "{e}"
        );
        assert!(
            e.contains("[0.0, 0.0]") && e.contains("[0.001, 0.0]"),
            "{e}"
        );
    }

    #[test]
    fn spacing_and_materials_are_named() {
        let a = scene_record(&tiny(|t| t));
        let finer = tiny(|t| t.replace("spacing = \"2 mm\"", "spacing = \"1.5 mm\""));
        let e = check_scene(&a, &finer, "run r.h5").unwrap_err().to_string();
        assert!(e.contains("particles.spacing differs"), "{e}");
        let other = tiny(|t| {
            t + "\n[materials.granite]\nmodel = \"elastic\"\ndensity = \"2650 kg/m^3\"\n\
                 youngs_modulus = \"50 GPa\"\npoisson_ratio = 0.25\n"
        });
        let e = check_scene(&a, &other, "run r.h5").unwrap_err().to_string();
        assert!(e.contains("materials.granite.model"), "{e}");
        // One changed key of the shipped granite is named with both values.
        let shipped = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/materials.toml"),
        )
        .unwrap();
        let start = shipped.find("[granite]").unwrap();
        let len = shipped[start + 1..]
            .find("\n[")
            .map_or(shipped.len() - start, |n| n + 1);
        let granite = shipped[start..start + len].replace("[granite]", "[materials.granite]");
        assert!(granite.contains("d2 = 0.70"), "{granite}");
        let d2 = tiny(|t| t + "\n" + &granite.replace("d2 = 0.70", "d2 = 0.80"));
        let e = check_scene(&a, &d2, "run r.h5").unwrap_err().to_string();
        assert!(
            e.contains(
                "materials.granite.d2 differs; materials.granite.d2 is 0.7 in the file, 0.8"
            ),
            "{e}"
        );
        let e = check_scene("", &other, "run r.h5").unwrap_err().to_string();
        assert!(e.contains("no scene record"), "{e}");
    }
}
