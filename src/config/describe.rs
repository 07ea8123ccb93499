//! The resolved scene as `blastsph check` prints it: every value after defaults and units,
//! in mm, ms and the materials' models.

use super::Config;
use std::fmt::Write as _;

fn mm(x: f64) -> String {
    format!("{} mm", round(x * 1e3))
}

fn ms(t: f64) -> String {
    format!("{} ms", round(t * 1e3))
}

fn point(p: [f64; 2]) -> String {
    format!("({}, {}) mm", round(p[0] * 1e3), round(p[1] * 1e3))
}

/// `x` without the float noise of a unit conversion (12 significant digits).
fn round(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let digits = 11 - x.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits.clamp(-300, 300));
    (x * scale).round() / scale
}

impl Config {
    /// The resolved scene, one item per line.
    pub fn describe(&self) -> String {
        let s = &self.scene;
        let p = &s.particles;
        let mut out = String::new();
        let _ = writeln!(out, "scene {} ({})", s.name, self.path.display());
        let (lo, hi) = s.domain;
        let _ = writeln!(out, "domain: {} to {}", point(lo), point(hi));
        let _ = writeln!(
            out,
            "particles: spacing {}, {} layout from a {} lattice, tolerance {} x spacing, at most {} iterations",
            mm(p.spacing),
            p.method.name(),
            p.lattice.name(),
            p.tolerance,
            p.max_iterations
        );
        if let Some(g) = &p.grading {
            let f = s.size_field();
            let levels: Vec<String> = (0..f.levels()).map(|k| mm(f.level_spacing(k))).collect();
            let _ = writeln!(
                out,
                "grading: {} at the hole walls and inside the holes, growth {} per spacing, {} band(s); lattice levels {}; points beside the changes {}",
                mm(g.wall_spacing),
                g.growth,
                g.bands.len(),
                levels.join(", "),
                if g.relax_transitions { "relaxed" } else { "as laid" }
            );
        }
        if s.explosive_radius > 0.0 {
            let _ = writeln!(
                out,
                "charge: explosive diameter {}, tube wall {}, slit width {}",
                mm(2.0 * s.explosive_radius),
                mm(s.tube_radius - s.explosive_radius),
                mm(s.slit_width)
            );
        }
        let _ = writeln!(out, "holes: {}", s.holes.len());
        for (i, h) in s.holes.iter().enumerate() {
            let points: Vec<String> = h.detonation_points.iter().map(|&q| point(q)).collect();
            let _ = writeln!(
                out,
                "  holes[{i}]: centre {}, diameter {}, charge {:?}, direction {} deg, delay {}, detonation at {}",
                point(h.centre),
                mm(2.0 * h.radius),
                h.charge,
                round(h.direction.to_degrees()),
                ms(h.delay),
                points.join(", ")
            );
            if let Some((depth, width)) = h.notch {
                let _ = writeln!(
                    out,
                    "    notches along the direction, both sides: depth {}, width {}",
                    mm(depth),
                    mm(width)
                );
            }
        }
        let _ = writeln!(out, "regions: {}", s.regions.len());
        for r in &s.regions {
            let _ = writeln!(
                out,
                "  {}: {}, thinnest part {}",
                r.name,
                r.material,
                mm(r.thinnest)
            );
        }
        let _ = writeln!(out, "materials: {}", self.materials.len());
        for (name, table) in &self.materials {
            let model = table.get("model").and_then(|v| v.as_str()).unwrap_or("?");
            let density = self
                .density(name)
                .map_or("?".to_string(), |d| format!("{} kg/m^3", round(d)));
            let _ = writeln!(out, "  {name}: model {model}, density {density}");
        }
        let r = &self.run;
        let _ = writeln!(
            out,
            "run: end time {}, output every {}, CFL {}, kernel {:?}, h = {} x spacing, \
             artificial viscosity alpha {} beta {}, artificial stress {}, XSPH {}, kernel correction {}, fluid h {}, {}",
            ms(r.end_time),
            ms(r.output_interval),
            r.cfl,
            r.sph.kernel,
            r.sph.h_over_dx,
            r.sph.av_alpha,
            r.sph.av_beta,
            r.sph.artificial_stress,
            r.sph.xsph,
            r.sph.kernel_correction,
            match r.fluid_h {
                None => "fixed".to_string(),
                Some(f) if f.grow_only =>
                    format!("grows as the density falls, up to {}", mm(f.h_max)),
                Some(f) => format!("follows the density up to {}", mm(f.h_max)),
            },
            match r.time_levels {
                0 => "single-rate steps".to_string(),
                k => format!("multi-rate steps up to {} x the finest", 1u32 << k),
            }
        );
        for b in &r.boundaries {
            let _ = writeln!(
                out,
                "  boundary {:?}: {:?} at {}",
                b.side,
                b.kind,
                mm(b.position)
            );
        }
        for g in &r.gauges {
            let _ = writeln!(out, "  gauge {} at {}", g.name, point(g.at));
        }
        let compression = match self.output.compression {
            Some(level) => format!("deflate level {level}"),
            None => "off".to_string(),
        };
        let _ = write!(out, "output: compression {compression}");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_description_names_every_part() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/tiny.toml");
        let d = Config::load(&path).unwrap().describe();
        for part in [
            "scene tiny",
            "domain: (-60, -60) mm to (60, 60) mm",
            "spacing 2 mm, adaptive",
            "explosive diameter 24 mm, tube wall 8 mm, slit width 4 mm",
            "holes[0]: centre (0, 0) mm, diameter 48 mm, charge Shaped",
            "granite: model jh2",
            "end time 0.05 ms, output every 0.01 ms",
            "gauge shaped at (40, 0) mm",
        ] {
            assert!(d.contains(part), "{part:?} missing from\n{d}");
        }
        assert!(
            !d.contains("notches"),
            "tiny.toml has no notched hole:\n{d}"
        );
    }

    #[test]
    fn notched_holes_are_described() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/tiny.toml");
        let text = std::fs::read_to_string(&path).unwrap().replace(
            "charge = \"shaped\"",
            "charge = \"plain\"\nnotch_depth = \"8 mm\"\nnotch_width = \"4 mm\"",
        );
        let d = Config::from_text(&text, &path).unwrap().describe();
        assert!(
            d.contains("notches along the direction, both sides: depth 8 mm, width 4 mm"),
            "{d}"
        );
    }
}
