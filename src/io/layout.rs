//! The layout file written by `blastsph generate -o FILE.h5` and read back by `run`.
//!
//! One row per particle in the root group, rows in rank order (the writer's strips):
//! `id` (u64), `x` (N × 2, m), `region` (u16), `material` (u16), `volume` (m², per metre of
//! thickness), `mass` (kg/m, per metre of thickness), `spacing` (m), `owner` (i32, writer rank).
//! Root attributes: `format` = "blastsph-layout", `version`, `method`, `config` (the TOML
//! text), `metrics` (JSON), `units` (JSON: dataset → SI unit), `materials` and `regions`
//! (names by index), `strip_edges` (the writer's strip edges, ±inf outside), `particles`,
//! `ranks`, `scene` (the scene record of [`crate::config::scene_record`]) and `scene_digest`.
//! See docs/io.md.

use super::h5::{self, H5File, RowSubset};
use crate::config::Config;
use crate::geometry::Point;
use crate::layout::Layout;
use crate::parallel::{Comm, Strips};
use crate::{Error, Result};
use std::path::Path;

pub const LAYOUT_FORMAT: &str = "blastsph-layout";

/// Everything about a layout besides its particles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LayoutInfo {
    /// The scene config (TOML text) the layout was made from.
    pub config_text: String,
    /// "lattice" or "adaptive".
    pub method: String,
    /// The generator's metrics as JSON.
    pub metrics_json: String,
    /// Strip edges of the writer (`ranks + 1` values).
    pub strips_edges: Vec<f64>,
    /// Region names by region index.
    pub regions: Vec<String>,
    /// The scene record (geometry, materials, spacing) of the config; empty if the file has
    /// none.
    pub scene: String,
}

impl LayoutInfo {
    /// The info of a layout generated from `config` with `method` on `strips`.
    pub fn new(config: &Config, method: &str, metrics_json: String, strips: &Strips) -> LayoutInfo {
        LayoutInfo {
            config_text: config.text.clone(),
            method: method.to_string(),
            metrics_json,
            strips_edges: strips.edges.clone(),
            regions: config
                .scene
                .regions
                .iter()
                .map(|r| r.name.clone())
                .collect(),
            scene: crate::config::scene_record(config),
        }
    }
}

/// Each dataset of a layout file and its SI unit (2-D: volume and mass per metre of thickness).
pub const LAYOUT_UNITS: [(&str, &str); 8] = [
    ("id", "1"),
    ("x", "m"),
    ("region", "1"),
    ("material", "1"),
    ("volume", "m^2"),
    ("mass", "kg/m"),
    ("spacing", "m"),
    ("owner", "1"),
];

/// JSON object mapping names to units.
pub fn units_json(units: &[(&str, &str)]) -> String {
    let map: serde_json::Map<String, serde_json::Value> = units
        .iter()
        .map(|(k, v)| (k.to_string(), serde_json::Value::String(v.to_string())))
        .collect();
    serde_json::Value::Object(map).to_string()
}

/// Collectively write this rank's particles of `layout` to `path`.
pub fn write_layout(
    comm: &dyn Comm,
    path: &Path,
    layout: &Layout,
    info: &LayoutInfo,
) -> Result<()> {
    crate::parallel::agree(comm, check_lengths(layout))?;
    let file = H5File::create(comm, path)?;
    let root = file.root();
    let (total, _) = comm.offsets(layout.len());
    h5::set_str_attr(root, "format", LAYOUT_FORMAT)?;
    h5::set_str_attr(root, "version", crate::VERSION)?;
    h5::set_str_attr(root, "method", &info.method)?;
    h5::set_str_attr(root, "config", &info.config_text)?;
    h5::set_str_attr(root, "metrics", &info.metrics_json)?;
    h5::set_str_attr(root, "units", &units_json(&LAYOUT_UNITS))?;
    h5::set_strs_attr(root, "materials", &layout.materials)?;
    h5::set_strs_attr(root, "regions", &info.regions)?;
    h5::set_nums_attr(root, "strip_edges", &info.strips_edges)?;
    h5::set_num_attr(root, "particles", total as u64)?;
    h5::set_num_attr(root, "ranks", comm.size() as u64)?;
    h5::set_str_attr(root, "scene", &info.scene)?;
    h5::set_str_attr(root, "scene_digest", &crate::config::digest(&info.scene))?;

    let owner = vec![comm.rank() as i32; layout.len()];
    h5::write_distributed(comm, &file, root, "id", &layout.id, 1)?;
    h5::write_distributed(comm, &file, root, "x", &h5::flatten(&layout.x), 2)?;
    h5::write_distributed(comm, &file, root, "region", &layout.region, 1)?;
    h5::write_distributed(comm, &file, root, "material", &layout.material, 1)?;
    h5::write_distributed(comm, &file, root, "volume", &layout.volume, 1)?;
    h5::write_distributed(comm, &file, root, "mass", &layout.mass, 1)?;
    h5::write_distributed(comm, &file, root, "spacing", &layout.spacing, 1)?;
    h5::write_distributed(comm, &file, root, "owner", &owner, 1)?;
    for (name, unit) in LAYOUT_UNITS {
        let ds = root.dataset(name)?;
        h5::set_str_attr(&ds, "unit", unit)?;
    }
    file.flush()
}

fn check_lengths(layout: &Layout) -> Result<()> {
    let n = layout.len();
    let lens = [
        ("x", layout.x.len()),
        ("region", layout.region.len()),
        ("material", layout.material.len()),
        ("volume", layout.volume.len()),
        ("mass", layout.mass.len()),
        ("spacing", layout.spacing.len()),
    ];
    for (name, len) in lens {
        if len != n {
            return Err(Error::Schema(format!(
                "layout column {name} has {len} rows, id has {n}"
            )));
        }
    }
    Ok(())
}

/// Collectively read the layout file `path`; each rank keeps the particles whose position
/// `keep` accepts (e.g. those inside its strip), in file order.
pub fn read_layout(
    comm: &dyn Comm,
    path: &Path,
    keep: impl Fn([f64; 2]) -> bool,
) -> Result<(Layout, LayoutInfo)> {
    let file = H5File::open(comm, path)?;
    let root = file.root();
    let format = h5::str_attr(root, "format").map_err(|_| Error::WrongFormat {
        path: path.to_path_buf(),
        kind: "layout",
        expected: LAYOUT_FORMAT,
        found: None,
    })?;
    if format != LAYOUT_FORMAT {
        return Err(Error::WrongFormat {
            path: path.to_path_buf(),
            kind: "layout",
            expected: LAYOUT_FORMAT,
            found: Some(format),
        });
    }
    let x_all: Vec<Point> = h5::unflatten(&h5::read_all::<f64>(&file, &root.dataset("x")?)?);
    let mask: Vec<bool> = x_all.iter().map(|&p| keep(p)).collect();
    let subset = RowSubset::from_mask(&mask);
    let x = x_all
        .iter()
        .zip(&mask)
        .filter(|(_, &k)| k)
        .map(|(&p, _)| p)
        .collect();
    let layout = Layout {
        id: subset.read(&root.dataset("id")?)?,
        x,
        region: subset.read(&root.dataset("region")?)?,
        material: subset.read(&root.dataset("material")?)?,
        volume: subset.read(&root.dataset("volume")?)?,
        mass: subset.read(&root.dataset("mass")?)?,
        spacing: subset.read(&root.dataset("spacing")?)?,
        materials: h5::strs_attr(root, "materials")?,
    };
    let info = LayoutInfo {
        config_text: h5::str_attr(root, "config")?,
        method: h5::str_attr(root, "method")?,
        metrics_json: h5::str_attr(root, "metrics")?,
        strips_edges: h5::nums_attr(root, "strip_edges")?,
        regions: h5::strs_attr(root, "regions")?,
        scene: h5::str_attr(root, "scene").unwrap_or_default(),
    };
    Ok((layout, info))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parallel::Serial;

    fn sample() -> (Layout, LayoutInfo) {
        let n = 7;
        let layout = Layout {
            id: (0..n as u64).map(|i| 100 + i).collect(),
            x: (0..n)
                .map(|i| [i as f64 * 1e-3, -(i as f64) * 2e-3])
                .collect(),
            region: (0..n).map(|i| (i % 3) as u16).collect(),
            material: (0..n).map(|i| (i % 2) as u16).collect(),
            volume: vec![1e-6; n],
            mass: (0..n).map(|i| 2.7e-3 + i as f64 * 1e-6).collect(),
            spacing: vec![1e-3; n],
            materials: vec!["granite".into(), "pvc".into()],
        };
        let info = LayoutInfo {
            config_text: "[scene]\nname = \"t\"\n".into(),
            method: "lattice".into(),
            metrics_json: r#"{"particles": 7}"#.into(),
            strips_edges: vec![f64::NEG_INFINITY, f64::INFINITY],
            regions: vec!["rock".into(), "tube".into(), "explosive".into()],
            scene: "particles.spacing = 0.001 m".into(),
        };
        (layout, info)
    }

    #[test]
    fn layout_round_trips_and_filters() {
        let dir = std::env::temp_dir().join(format!("blastsph-layout-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("layout.h5");
        let (layout, info) = sample();
        write_layout(&Serial, &path, &layout, &info).unwrap();

        let (back, back_info) = read_layout(&Serial, &path, |_| true).unwrap();
        assert_eq!(back.id, layout.id);
        assert_eq!(back.x, layout.x);
        assert_eq!(back.region, layout.region);
        assert_eq!(back.material, layout.material);
        assert_eq!(back.volume, layout.volume);
        assert_eq!(back.mass, layout.mass);
        assert_eq!(back.spacing, layout.spacing);
        assert_eq!(back.materials, layout.materials);
        assert_eq!(back_info, info);

        // Keep x in [2 mm, 4 mm]: ids 102..=104.
        let (part, _) = read_layout(&Serial, &path, |p| p[0] > 1.5e-3 && p[0] < 4.5e-3).unwrap();
        assert_eq!(part.id, vec![102, 103, 104]);
        assert_eq!(part.x, layout.x[2..5].to_vec());
        assert_eq!(part.mass, layout.mass[2..5].to_vec());

        let units: serde_json::Value = serde_json::from_str(
            &h5::str_attr(H5File::open(&Serial, &path).unwrap().root(), "units").unwrap(),
        )
        .unwrap();
        assert_eq!(units["mass"], "kg/m");
    }

    #[test]
    fn info_names_the_config_regions() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/tiny.toml");
        let config = Config::load(&path).unwrap();
        let info = LayoutInfo::new(&config, "adaptive", "{}".into(), &Strips::single());
        assert_eq!(info.regions.len(), config.scene.regions.len());
        assert_eq!(info.regions[0], config.scene.regions[0].name);
        assert_eq!(info.config_text, config.text);
        assert_eq!(info.strips_edges, vec![f64::NEG_INFINITY, f64::INFINITY]);
    }

    #[test]
    fn mismatched_columns_are_refused() {
        let (mut layout, info) = sample();
        layout.mass.pop();
        let path = std::env::temp_dir().join("blastsph-layout-bad.h5");
        let err = write_layout(&Serial, &path, &layout, &info).unwrap_err();
        assert!(err.to_string().contains("mass"), "{err}");
    }
}
