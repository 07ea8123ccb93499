//! The run file of a simulation: snapshots every output interval (the full state, so that a
//! restart continues bit for bit), the totals and gauge series every step, XDMF beside it.
//!
//! A snapshot holds the state at the top of a step (x^n, v^(n−1/2), ρ^n, …, history^n); the
//! previous and first dt go to the root attribute `restart/NNNNNN` as exact bit patterns.

use super::state::{State, MAX_LEVEL};
use super::stops::next_output_time;
use super::{Simulation, Totals};
use crate::config::{Config, OutputConfig};
use crate::io::{read_series, read_snapshot, Column, RunFile, SnapshotData};
use crate::materials::{Material, HISTORY};
use crate::parallel::{Comm, Strips};
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// The totals series: name and SI unit of each column (2-D: per metre of thickness).
pub const TOTALS: &[(&str, &str)] = &[
    ("step", "1"),
    ("time", "s"),
    ("mass", "kg/m"),
    ("momentum_x", "kg/s"),
    ("momentum_y", "kg/s"),
    ("kinetic", "J/m"),
    ("internal", "J/m"),
    ("total", "J/m"),
];
/// A gauge series: name and SI unit of each column.
pub const GAUGE: &[(&str, &str)] = &[
    ("time", "s"),
    ("sxx", "Pa"),
    ("syy", "Pa"),
    ("sxy", "Pa"),
    ("szz", "Pa"),
    ("von_mises", "Pa"),
    ("vx", "m/s"),
    ("vy", "m/s"),
];
/// The SI unit of each material history field a material names (`Material::history_names`);
/// `1` is dimensionless (fractions, strains, counts, keys).
pub const HISTORY_UNITS: &[(&str, &str)] = &[
    ("damage", "1"),
    ("plastic_strain", "1"),
    ("bulking_pressure", "Pa"),
    ("crack", "1"),
    ("tensile_damage", "1"),
    ("active_flaws", "1"),
    ("next_flaw_strain", "1"),
    ("flaw_key", "1"),
    ("flaw_kv", "1"),
    ("grain_radius", "m"),
    ("lighting_time", "s"),
    ("burn_fraction", "1"),
    ("burn_width", "m"),
    ("back_xx", "Pa"),
    ("back_yy", "Pa"),
    ("back_xy", "Pa"),
    ("failed", "1"),
];

/// The unit of the named history field `name`.
pub fn history_unit(name: &str) -> Result<&'static str> {
    HISTORY_UNITS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, u)| *u)
        .ok_or_else(|| Error::Schema(format!("history field {name} has no unit in HISTORY_UNITS")))
}

/// The unit of raw history slot `k`: the unit of what every material keeps there when they
/// agree, else `by material: NAME=UNIT; …` (`unused` where a material keeps nothing).
fn slot_unit(materials: &[Box<dyn Material>], k: usize) -> Result<String> {
    let mut units = Vec::new();
    for m in materials {
        let unit = match m.history_names().get(k) {
            Some(name) => history_unit(name)?,
            None => "unused",
        };
        units.push((m.name(), unit));
    }
    let used: Vec<&str> = units
        .iter()
        .map(|u| u.1)
        .filter(|u| *u != "unused")
        .collect();
    Ok(match used.first() {
        None => "unused".to_string(),
        Some(first) if used.iter().all(|u| u == first) => first.to_string(),
        _ => {
            let list: Vec<String> = units.iter().map(|(m, u)| format!("{m}={u}")).collect();
            format!("by material: {}", list.join("; "))
        }
    })
}
const HISTORY_COLUMNS: [&str; HISTORY] = [
    "history_0",
    "history_1",
    "history_2",
    "history_3",
    "history_4",
    "history_5",
    "history_6",
    "history_7",
    "history_8",
    "history_9",
];

pub struct Output {
    file: RunFile,
    path: PathBuf,
    next_index: usize,
    next_time: f64,
    /// Step of the last snapshot written (or resumed from).
    last_step: Option<u64>,
    /// Totals rows recorded since the last write (flattened; rank 0 only). Only unwritten
    /// rows are held: a run's memory does not grow with its step count (kept rows, one small
    /// allocation per step between the step's large buffers, grew rank 0's heap by about
    /// 20 bytes per particle and step).
    totals: Vec<f64>,
    /// Rows of every series in the file (rank 0; one row per step in each series).
    series_written: usize,
    /// Each gauge's rows since the last write (flattened; rank 0 only).
    gauges: Vec<Vec<f64>>,
}

fn bits(x: f64) -> String {
    format!("{:016x}", x.to_bits())
}

fn from_bits(s: &str, what: &str) -> Result<f64> {
    u64::from_str_radix(s, 16)
        .map(f64::from_bits)
        .map_err(|_| Error::Schema(format!("restart attribute {what}: bad value {s:?}")))
}

impl Output {
    /// A new run file with the config text, its scene record, version, the layout `method`
    /// ("lattice" or "adaptive"), materials and gauge particles.
    pub fn create(sim: &Simulation, path: &Path, config: &Config, method: &str) -> Result<Output> {
        let scene = crate::config::scene_record(config);
        let names: Vec<&str> = sim.materials.iter().map(|m| m.name()).collect();
        let gauges: Vec<String> = sim
            .gauges
            .iter()
            .map(|g| format!("{} {}", g.name, g.id))
            .collect();
        let file = RunFile::create_compressed(
            sim.comm,
            path,
            &[
                ("config", config.text.clone()),
                ("scene_digest", crate::config::digest(&scene)),
                ("scene", scene),
                ("method", method.to_string()),
                ("materials", names.join("\n")),
                ("gauges", gauges.join("\n")),
            ],
            config.output.compression,
        )?;
        Ok(Output {
            file,
            path: path.to_path_buf(),
            next_index: 0,
            next_time: 0.0,
            last_step: None,
            totals: Vec::new(),
            series_written: 0,
            gauges: vec![Vec::new(); sim.gauges.len()],
        })
    }

    /// Reopen a run file to continue after its last snapshot; series rows recorded after that
    /// snapshot are dropped (they will be computed again).
    pub fn resume(
        comm: &dyn Comm,
        path: &Path,
        snapshot: &SnapshotData,
        options: &OutputConfig,
    ) -> Result<Output> {
        let file = RunFile::open_append_compressed(comm, path, options.compression)?;
        file.complete_connectivity(comm)?;
        let gauges_attr = file.attr("gauges")?;
        let gauge_names: Vec<&str> = gauges_attr
            .lines()
            .filter_map(|l| l.rsplit_once(' ').map(|(n, _)| n))
            .collect();
        // Rows are one per step, in step order, in the totals and every gauge series alike:
        // those of the steps before the snapshot's stay, the next write cuts the rest.
        let kept = read_series(comm, path, "totals")?
            .rows
            .iter()
            .take_while(|r| (r[0] as u64) < snapshot.step)
            .count();
        Ok(Output {
            file,
            path: path.to_path_buf(),
            next_index: snapshot.index + 1,
            next_time: f64::NAN,
            last_step: Some(snapshot.step),
            series_written: kept,
            totals: Vec::new(),
            gauges: vec![Vec::new(); gauge_names.len()],
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Time of the next periodic snapshot.
    pub fn last_written(&self) -> usize {
        self.next_index
    }

    /// Record one step's totals and gauge readings.
    pub fn record(&mut self, sim: &Simulation, t: &Totals) {
        let readings = sim.read_gauges();
        if sim.comm.rank() != 0 {
            return;
        }
        self.totals.extend_from_slice(&[
            t.step as f64,
            t.time,
            t.mass,
            t.momentum[0],
            t.momentum[1],
            t.kinetic,
            t.internal,
            t.kinetic + t.internal,
        ]);
        for (rows, r) in self.gauges.iter_mut().zip(readings) {
            rows.extend_from_slice(&[
                t.time,
                r.stress[0],
                r.stress[1],
                r.stress[2],
                r.stress[3],
                r.von_mises,
                r.velocity[0],
                r.velocity[1],
            ]);
        }
    }

    /// Write a snapshot if the simulated time has reached the next output time (the solver
    /// lands on the output times exactly).
    pub fn maybe_snapshot(&mut self, sim: &Simulation) -> Result<()> {
        if self.next_time.is_nan() {
            self.next_time = next_output_time(sim.time, sim.run.output_interval);
        }
        if sim.time >= self.next_time {
            self.snapshot(sim)?;
        }
        Ok(())
    }

    /// Write a snapshot of the current state unless the last one is of this step already
    /// (the end of a run, or a breakdown, right after an output time).
    pub fn final_snapshot(&mut self, sim: &Simulation) -> Result<()> {
        if self.last_step == Some(sim.step) {
            return Ok(());
        }
        self.snapshot(sim)
    }

    /// Write a snapshot of the current state and the series so far.
    pub fn snapshot(&mut self, sim: &Simulation) -> Result<()> {
        let st = &sim.state;
        let n = st.owned;
        let material: Vec<i32> = st.material[..n].iter().map(|&m| m as i32).collect();
        let flags: Vec<i32> = st.flags[..n].iter().map(|&f| f as i32).collect();
        let rank = vec![sim.comm.rank() as i32; n];
        let level: Vec<i32> = st.level[..n].iter().map(|&l| l as i32).collect();
        let slots: Vec<Vec<f64>> = (0..HISTORY)
            .map(|k| st.history[..n].iter().map(|h| h[k]).collect())
            .collect();
        let named = named_history(sim, st);
        let mut columns = vec![
            Column::new("id", "1", &st.id[..n]),
            Column::new("x", "m", &st.x[..n]),
            Column::new("v", "m/s", &st.v[..n]),
            Column::new("rho", "kg/m^3", &st.rho[..n]),
            Column::new("p", "Pa", &st.p[..n]),
            Column::new("s", "Pa", &st.s[..n]),
            Column::new("e", "J/kg", &st.e[..n]),
            Column::new("mass", "kg/m", &st.mass[..n]),
            Column::new("c", "m/s", &st.c[..n]),
            Column::new("h", "m", &st.h[..n]),
            Column::new("material", "1", &material),
            Column::new("flags", "1", &flags),
            Column::new("rank", "1", &rank),
        ];
        let slot_units = (0..HISTORY)
            .map(|k| slot_unit(&sim.materials, k))
            .collect::<Result<Vec<_>>>()?;
        for (k, slot) in slots.iter().enumerate() {
            columns.push(Column::new(HISTORY_COLUMNS[k], &slot_units[k], slot));
        }
        let named_units = named
            .iter()
            .map(|(name, _)| history_unit(name))
            .collect::<Result<Vec<_>>>()?;
        for ((name, values), unit) in named.iter().zip(named_units) {
            columns.push(Column::new(name, unit, values));
        }
        if sim.run.time_levels > 0 {
            // Each particle's previous step: a restart's first kicks need it.
            columns.push(Column::new("dt_own", "s", &st.dt_own[..n]));
            columns.push(Column::new("level", "1", &level));
        }
        let index = self.next_index;
        self.file
            .write_snapshot(sim.comm, index, sim.time, sim.step, &columns)?;
        self.file.set_attr(
            &format!("restart_{index:06}"),
            &format!("{} {}", bits(sim.dt_prev), bits(sim.dt_first)),
        )?;
        self.write_series(sim.comm)?;
        self.next_index += 1;
        self.last_step = Some(sim.step);
        self.next_time = next_output_time(sim.time, sim.run.output_interval);
        Ok(())
    }

    /// Bring the series datasets up to the rows so far (appending the new rows), and forget
    /// the rows written (their buffers are kept for the next interval's rows).
    pub fn write_series(&mut self, comm: &dyn Comm) -> Result<()> {
        let from = self.series_written;
        self.file
            .append_series(comm, "totals", TOTALS, &self.totals, from)?;
        let attr = self.file.attr("gauges")?;
        for (line, rows) in attr.lines().zip(&self.gauges) {
            let name = line.rsplit_once(' ').map(|(n, _)| n).unwrap_or(line);
            self.file
                .append_series(comm, &format!("gauges/{name}"), GAUGE, rows, from)?;
        }
        self.series_written += self.totals.len() / TOTALS.len();
        self.totals.clear();
        for rows in &mut self.gauges {
            rows.clear();
        }
        Ok(())
    }
}

/// The materials' named history fields: each named slot of a particle's own material, zero for
/// particles of materials without that name.
fn named_history(sim: &Simulation, st: &State) -> Vec<(&'static str, Vec<f64>)> {
    let mut names: Vec<&'static str> = Vec::new();
    for m in &sim.materials {
        for n in m.history_names() {
            if !names.contains(n) {
                names.push(n);
            }
        }
    }
    names
        .into_iter()
        .map(|name| {
            let slot: Vec<Option<usize>> = sim
                .materials
                .iter()
                .map(|m| m.history_names().iter().position(|n| *n == name))
                .collect();
            let values = (0..st.owned)
                .map(|i| match slot[st.material[i] as usize] {
                    Some(k) => st.history[i][k],
                    None => 0.0,
                })
                .collect();
            (name, values)
        })
        .collect()
}

/// What a restart needs from a run file: the last snapshot's rows (split over the ranks by
/// uniform strips of the domain; the solver re-balances), dt's, and the gauge particles.
pub struct RestartPoint {
    pub snapshot: SnapshotData,
    pub dt_prev: f64,
    pub dt_first: f64,
    pub gauges: Vec<(String, u64)>,
    pub materials: Vec<String>,
}

pub fn read_restart(comm: &dyn Comm, path: &Path, config: &Config) -> Result<RestartPoint> {
    let (rank, size) = (comm.rank(), comm.size());
    let keep = |p| Strips::in_uniform_strip(p, config.scene.domain, rank, size);
    let file = RunFile::open_append(comm, path)?;
    let what = format!("run file {}", path.display());
    crate::config::check_scene(&file.attr("scene").unwrap_or_default(), config, &what)?;
    let snapshot = read_snapshot(comm, path, None, keep)?;
    let dts = file.attr(&format!("restart_{:06}", snapshot.index))?;
    let mut it = dts.split_whitespace();
    let dt_prev = from_bits(it.next().unwrap_or(""), "dt_prev")?;
    let dt_first = from_bits(it.next().unwrap_or(""), "dt_first")?;
    let gauges = file
        .attr("gauges")?
        .lines()
        .filter_map(|l| {
            let (n, id) = l.rsplit_once(' ')?;
            Some((n.to_string(), id.parse().ok()?))
        })
        .collect();
    let materials = file
        .attr("materials")?
        .lines()
        .map(str::to_string)
        .collect();
    Ok(RestartPoint {
        snapshot,
        dt_prev,
        dt_first,
        gauges,
        materials,
    })
}

/// Rebuild the owned state from snapshot rows.
pub fn state_from_snapshot(s: &SnapshotData) -> Result<State> {
    let mut st = State {
        id: s.values::<u64>("id")?.to_vec(),
        x: s.values::<[f64; 2]>("x")?.to_vec(),
        v: s.values::<[f64; 2]>("v")?.to_vec(),
        rho: s.values::<f64>("rho")?.to_vec(),
        p: s.values::<f64>("p")?.to_vec(),
        s: s.values::<[f64; 4]>("s")?.to_vec(),
        e: s.values::<f64>("e")?.to_vec(),
        mass: s.values::<f64>("mass")?.to_vec(),
        c: s.values::<f64>("c")?.to_vec(),
        h: s.values::<f64>("h")?.to_vec(),
        material: s
            .values::<i32>("material")?
            .iter()
            .map(|&m| m as u16)
            .collect(),
        flags: s.values::<i32>("flags")?.iter().map(|&f| f as u8).collect(),
        ..Default::default()
    };
    let n = st.id.len();
    st.history = vec![[0.0; HISTORY]; n];
    for (k, name) in HISTORY_COLUMNS.iter().enumerate() {
        for (h, &v) in st.history.iter_mut().zip(s.values::<f64>(name)?) {
            h[k] = v;
        }
    }
    st.failed = vec![false; n];
    // A multi-rate run's own steps (its kicks need them); a single-rate run's is its dt_prev,
    // which the restart fills in.
    st.dt_own = match s.values::<f64>("dt_own") {
        Ok(v) => v.to_vec(),
        Err(_) => vec![0.0; n],
    };
    st.level = vec![0; n];
    st.x_start = vec![[[0.0; 2]; MAX_LEVEL]; n];
    st.owned = n;
    Ok(st)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::MaterialTable;

    /// Every history field of every shipped material (JH-2 with and without flaws) has a unit.
    #[test]
    fn every_history_field_has_a_unit() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/materials.toml");
        let file: MaterialTable = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let mut tables: Vec<(String, MaterialTable)> = Vec::new();
        for (name, table) in &file {
            let table = table.as_table().unwrap().clone();
            if table.contains_key("tensile_failure") {
                let hydro = crate::materials::with_tensile_failure(&table, "hydro");
                tables.push((format!("{name}_hydro"), hydro));
            }
            tables.push((name.clone(), table));
        }
        let materials: Vec<Box<dyn Material>> = tables
            .iter()
            .map(|(name, table)| crate::materials::from_table(name, table).unwrap())
            .collect();
        assert!(materials.iter().any(|m| m.history_names().len() == 10));
        for m in &materials {
            for name in m.history_names() {
                let unit = history_unit(name).unwrap();
                assert!(!unit.is_empty(), "{}: {name}", m.name());
            }
        }
        // Slot 0 holds damage (granite), lighting time (emulsion), plastic strain (pvc).
        let slot0 = slot_unit(&materials, 0).unwrap();
        assert!(
            slot0.starts_with("by material: ") && slot0.contains("emulsion=s"),
            "{slot0}"
        );
        assert!(history_unit("no_such_field").is_err());
    }
}
