//! LS-DYNA keyword deck of a scene (`blastsph generate CONFIG --lsdyna FILE.k`), for the
//! paper's MATLAB → LS-DYNA workflow: a deck LS-DYNA can run as it is.
//!
//! Contents, in order: *KEYWORD, *TITLE, the controls (termination, time step, SPH in 2-D plane
//! strain), per material its *MAT (+ *EOS), per part its *PART + *SECTION_SPH, the
//! *INITIAL_DETONATION points of every charged hole with its delay, the output databases
//! (d3plot at the output interval; glstat and matsum for the totals; the gauges as nodout and
//! sphout histories), the domain sides (*BOUNDARY_SPH_NON_REFLECTING, *BOUNDARY_SPH_SYMMETRY_PLANE,
//! *BOUNDARY_SPC_SET on the fixed layers), *NODE and *ELEMENT_SPH. What has no LS-DYNA
//! counterpart is listed in `$` comments where it would go (and in docs/io.md).
//!
//! Units kg, m, s (N, Pa, J, kg/m^3): the code's SI, so every constant is written as parsed
//! (through the same structs the solver builds from the materials file); the 2-D plane-strain
//! masses are per metre of thickness.
//!
//! Ids: material index + 1 is the *MAT id (and the *EOS id of a material with an EOS); part
//! ids are material index + 1, then one more explosive part per further charged hole, so that
//! each hole's detonation lights only its own charge; secid = pid. Node id = element id =
//! particle id + 1, sorted by id, so the file does not depend on the number of ranks.
//! Fixed-width cards: 10-column fields for every card but *NODE (I8 + 3 × E16 + 2 × I8) and
//! *ELEMENT_SPH (I8 + I8 + E16).

mod controls;
#[cfg(test)]
mod deck_reader;
#[cfg(test)]
mod material_tests;
mod materials;
#[cfg(test)]
mod scene_tests;
#[cfg(test)]
mod tests;

use crate::config::{Config, RegionKind};
use crate::layout::Layout;
use crate::parallel::Comm;
use crate::{Error, Result};
use std::fmt::Write as _;
use std::path::Path;

/// Largest id that fits an I8 field.
const MAX_ID: u64 = 99_999_999;
/// Columns of a *PART heading.
const HEADING: usize = 70;

/// A real in a 16-character field: `-1.23456789E-03` (upper-case exponent, sign, 2+ digits).
fn e16(v: f64) -> String {
    let s = format!("{v:.8E}");
    let (mantissa, exponent) = s.split_once('E').unwrap_or((&s, "0"));
    let (sign, digits) = match exponent.strip_prefix('-') {
        Some(d) => ('-', d),
        None => ('+', exponent),
    };
    format!("{:>16}", format!("{mantissa}E{sign}{digits:0>2}"))
}

/// A real in a 10-character field. The shortest text that reads back exactly (plain, else
/// with an exponent) when it fits in 9 columns, so that a blank separates the fields, else in
/// 10; otherwise the nearest rounding that fits: in 9 columns if that is within 10^-6, else 10.
fn f10(v: f64) -> String {
    // Debug keeps "2.0" a real ("1e20" is written "1E20", as {:E} writes).
    let exact = [format!("{v:?}").replace('e', "E"), format!("{v:E}")];
    for width in [9, 10] {
        if let Some(s) = exact.iter().find(|s| s.len() <= width) {
            return format!("{s:>10}");
        }
    }
    let mut candidates: Vec<String> = Vec::new();
    for p in 0..=8 {
        candidates.push(trim_mantissa(&format!("{v:.p$E}")));
        candidates.push(trim_mantissa(&format!("{v:.p$}")));
    }
    let error = |s: &String| s.parse::<f64>().map_or(f64::INFINITY, |b| (b - v).abs());
    let best = |width: usize| {
        candidates
            .iter()
            .filter(|s| s.len() <= width)
            .min_by(|a, b| error(a).total_cmp(&error(b)).then(a.len().cmp(&b.len())))
            .cloned()
    };
    let text = match (best(9), best(10)) {
        (Some(s), _) if error(&s) <= 1e-6 * v.abs() => s,
        (_, Some(s)) => s,
        _ => format!("{v:.0E}"),
    };
    format!("{text:>10}")
}

/// "4.00000E-1" → "4.0E-1", "2.50000" → "2.5": trailing zeros of the mantissa dropped.
fn trim_mantissa(s: &str) -> String {
    let (mantissa, exponent) = match s.split_once('E') {
        Some((m, e)) => (m, format!("E{e}")),
        None => (s, String::new()),
    };
    if !mantissa.contains('.') {
        return format!("{mantissa}.0{exponent}");
    }
    let m = mantissa.trim_end_matches('0');
    let m = if m.ends_with('.') {
        format!("{m}0")
    } else {
        m.to_string()
    };
    format!("{m}{exponent}")
}

/// One field of a 10-column card.
#[derive(Clone, Copy, Debug)]
enum Field {
    I(i64),
    R(f64),
}

/// The deck as it is written, and what the cards being written are about (for errors).
struct Deck {
    out: String,
    keyword: String,
    about: String,
}

impl Deck {
    fn new(capacity: usize) -> Deck {
        Deck {
            out: String::with_capacity(capacity),
            keyword: String::new(),
            about: String::new(),
        }
    }

    /// Start a keyword; `about` names the config item its cards come from.
    fn keyword(&mut self, keyword: &str, about: &str) {
        self.keyword = keyword.to_string();
        self.about = about.to_string();
        let _ = writeln!(self.out, "*{keyword}");
    }

    /// `$` comment lines, wrapped at 80 columns.
    fn comment(&mut self, text: &str) {
        for paragraph in text.lines() {
            let mut line = String::new();
            for word in paragraph.split(' ') {
                if !line.is_empty() && line.len() + 1 + word.len() > 78 {
                    let _ = writeln!(self.out, "$ {line}");
                    line.clear();
                }
                if !line.is_empty() {
                    line.push(' ');
                }
                line.push_str(word);
            }
            let _ = writeln!(self.out, "$ {line}");
        }
    }

    /// A text line of at most `width` columns (a title or heading; longer text is cut).
    fn text(&mut self, text: &str, width: usize) {
        let line: String = text
            .chars()
            .filter(|c| !c.is_control())
            .take(width)
            .collect();
        let _ = writeln!(self.out, "{line}");
    }

    /// A card of 10-column fields after a `$#` line naming them. A real that is not finite
    /// (LS-DYNA cannot read it) is an error naming the config item, keyword and field.
    fn card(&mut self, names: &[&str], values: &[Field]) -> Result<()> {
        let mut header: String = names.iter().map(|n| format!("{n:>10}")).collect();
        header.replace_range(0..2, "$#");
        let _ = writeln!(self.out, "{header}");
        self.row(names, values)
    }

    /// A card of 10-column fields without the `$#` line (a further card of a list).
    fn row(&mut self, names: &[&str], values: &[Field]) -> Result<()> {
        debug_assert_eq!(names.len(), values.len());
        let mut line = String::with_capacity(10 * values.len());
        for (name, v) in names.iter().zip(values) {
            match *v {
                Field::I(i) if i.unsigned_abs() < 1_000_000_000 => {
                    let _ = write!(line, "{i:>10}");
                }
                Field::R(r) if r.is_finite() => line.push_str(&f10(r)),
                Field::I(i) => return Err(self.bad(name, i, "does not fit a 10-column field")),
                Field::R(r) => return Err(self.bad(name, r, "is not a finite number")),
            }
        }
        let _ = writeln!(self.out, "{line}");
        Ok(())
    }

    fn bad(&self, name: &str, value: impl std::fmt::Display, why: &str) -> Error {
        Error::field(
            &format!(
                "{} (LS-DYNA *{} {})",
                self.about,
                self.keyword,
                name.to_uppercase()
            ),
            value,
            why,
        )
    }
}

/// The whole layout, in id order.
struct Gathered {
    id: Vec<u64>,
    x: Vec<[f64; 2]>,
    material: Vec<u64>,
    region: Vec<u64>,
    mass: Vec<f64>,
    spacing: Vec<f64>,
}

fn gather(comm: &dyn Comm, layout: &Layout) -> Gathered {
    let ids: Vec<u64> = comm.all_gather_u64(&layout.id).concat();
    let widen = |v: &[u16]| v.iter().map(|&m| m as u64).collect::<Vec<_>>();
    let materials: Vec<u64> = comm.all_gather_u64(&widen(&layout.material)).concat();
    let regions: Vec<u64> = comm.all_gather_u64(&widen(&layout.region)).concat();
    let xs: Vec<f64> = comm
        .all_gather_f64(&layout.x.iter().flat_map(|p| *p).collect::<Vec<_>>())
        .concat();
    let masses: Vec<f64> = comm.all_gather_f64(&layout.mass).concat();
    let spacing: Vec<f64> = comm.all_gather_f64(&layout.spacing).concat();
    let mut order: Vec<usize> = (0..ids.len()).collect();
    order.sort_by_key(|&i| ids[i]);
    Gathered {
        id: order.iter().map(|&i| ids[i]).collect(),
        x: order.iter().map(|&i| [xs[2 * i], xs[2 * i + 1]]).collect(),
        material: order.iter().map(|&i| materials[i]).collect(),
        region: order.iter().map(|&i| regions[i]).collect(),
        mass: order.iter().map(|&i| masses[i]).collect(),
        spacing: order.iter().map(|&i| spacing[i]).collect(),
    }
}

/// The deck's parts: each particle's part id, each part's (heading, material index), and
/// each hole's explosive part id. The first hole charged with an explosive uses that
/// material's part; each further hole gets a part of its own of the same material.
struct Parts {
    of_particle: Vec<usize>,
    parts: Vec<(String, usize)>,
    of_hole: Vec<Option<usize>>,
}

fn assign_parts(all: &Gathered, materials: &[String], config: &Config) -> Parts {
    let mut parts: Vec<(String, usize)> = materials
        .iter()
        .enumerate()
        .map(|(i, n)| (n.clone(), i))
        .collect();
    let mut of_hole: Vec<Option<usize>> = vec![None; config.scene.holes.len()];
    let mut used = vec![false; materials.len()];
    let regions = &config.scene.regions;
    // Explosive regions in region order, so part ids follow the scene, not the particles.
    let mut region_part: Vec<Option<usize>> = vec![None; regions.len()];
    for (r, region) in regions.iter().enumerate() {
        let (RegionKind::Explosive, Some(h)) = (region.kind, region.hole) else {
            continue;
        };
        let Some(m) = materials.iter().position(|n| *n == region.material) else {
            continue;
        };
        let pid = match of_hole[h] {
            Some(pid) => pid,
            None if !used[m] => {
                used[m] = true;
                m + 1
            }
            None => {
                parts.push((format!("{} hole {h}", region.material), m));
                parts.len()
            }
        };
        of_hole[h] = Some(pid);
        region_part[r] = Some(pid);
    }
    let of_particle = all
        .material
        .iter()
        .zip(&all.region)
        .map(|(&m, &r)| {
            region_part
                .get(r as usize)
                .copied()
                .flatten()
                .unwrap_or(m as usize + 1)
        })
        .collect();
    Parts {
        of_particle,
        parts,
        of_hole,
    }
}

/// *PART and *SECTION_SPH of every part. CSLH = the run's h/dx; HMIN = HMAX = 1 holds each
/// solid particle's smoothing length at its initial value, as the code does; the fluid parts,
/// those with an *EOS, get HMIN = 0.2 (LS-DYNA's default; 1 with `run.fluid_h = "expand"`) and
/// HMAX = `run.fluid_h_max_ratio` when their h follows the density; SPHINI = h/dx × dx
/// when all the part's particles have the same spacing dx (the code's h exactly), else 0
/// (LS-DYNA finds each h from CSLH and the particle distances).
fn part_cards(
    deck: &mut Deck,
    all: &Gathered,
    parts: &Parts,
    materials: &[String],
    eos: &[bool],
    config: &Config,
) -> Result<()> {
    let run = &config.run;
    let (sphkern, kernel_note) = controls::sphkern(config);
    for (k, (heading, m)) in parts.parts.iter().enumerate() {
        let pid = k + 1;
        let mut spacing = all
            .spacing
            .iter()
            .zip(&parts.of_particle)
            .filter(|(_, &p)| p == pid)
            .map(|(s, _)| *s);
        let first = spacing.next();
        let uniform = first.filter(|&s0| spacing.all(|s| (s - s0).abs() <= 1e-12 * s0));
        let sphini = uniform.map_or(0.0, |dx| run.sph.h_over_dx * dx);
        let mid = (*m + 1) as i64;
        let about = format!("materials.{}", materials[*m]);
        deck.keyword("PART", &about);
        deck.comment(&format!("part {pid}: material {m} ({})", materials[*m]));
        deck.text(heading, HEADING);
        deck.card(
            &[
                "pid", "secid", "mid", "eosid", "hgid", "grav", "adpopt", "tmid",
            ],
            &[
                Field::I(pid as i64),
                Field::I(pid as i64),
                Field::I(mid),
                Field::I(if eos[*m] { mid } else { 0 }),
                Field::I(0),
                Field::I(0),
                Field::I(0),
                Field::I(0),
            ],
        )?;
        // Fluid parts (an *EOS) with density-following h: LS-DYNA varies h with the density
        // between HMIN and HMAX times its initial value.
        let (hmin, hmax) = match run.fluid_h {
            Some(f) if eos[*m] => (
                if f.grow_only { 1.0 } else { 0.2 },
                f.h_max / (run.sph.h_over_dx * config.scene.particles.spacing),
            ),
            _ => (1.0, 1.0),
        };
        deck.keyword("SECTION_SPH", "run.h_over_dx");
        if let Some(note) = kernel_note.filter(|_| k == 0) {
            deck.comment(note);
        }
        deck.card(
            &[
                "secid", "cslh", "hmin", "hmax", "sphini", "death", "start", "sphkern",
            ],
            &[
                Field::I(pid as i64),
                Field::R(run.sph.h_over_dx),
                Field::R(hmin),
                Field::R(hmax),
                Field::R(sphini),
                Field::R(1e20),
                Field::R(0.0),
                Field::I(sphkern),
            ],
        )?;
    }
    Ok(())
}

fn keyword_text(all: &Gathered, materials: &[String], config: &Config) -> Result<String> {
    if let Some(&big) = all.id.last().filter(|&&id| id + 1 > MAX_ID) {
        return Err(Error::Export(format!(
            "particle id {big} does not fit an 8-column node id (at most {})",
            MAX_ID - 1
        )));
    }
    let mut deck = Deck::new(all.id.len() * 90 + 32768);
    deck.keyword("KEYWORD", "");
    deck.keyword("TITLE", "scene.name");
    deck.text(&format!("blastsph scene {}", config.scene.name), 80);
    deck.comment(&format!(
        "Written by blastsph {}: {} SPH particles, 2-D plane strain (IDIM = 2).\n\
         Units: kg, m, s (force N, stress Pa, energy J, density kg/m^3); masses are per\n\
         metre of thickness. What each card maps from: docs/io.md, \"LS-DYNA deck\".",
        crate::VERSION,
        all.id.len()
    ));
    controls::control_cards(&mut deck, config)?;

    let parts = assign_parts(all, materials, config);
    // Each material's *MAT (+ *EOS) once, id = material index + 1.
    let mut eos = vec![false; materials.len()];
    for (index, name) in materials.iter().enumerate() {
        let table = config.materials.get(name).ok_or_else(|| {
            Error::field(
                &format!("materials.{name}"),
                "(missing)",
                "is used by the scene but not defined",
            )
        })?;
        eos[index] = materials::material_cards(&mut deck, name, table, index + 1)?;
    }
    part_cards(&mut deck, all, &parts, materials, &eos, config)?;
    controls::detonation_cards(&mut deck, config, &parts.of_hole)?;
    controls::database_cards(&mut deck, config, all)?;
    controls::boundary_cards(&mut deck, config, all)?;

    let out = &mut deck.out;
    out.push_str(
        "*NODE\n$#   nid               x               y               z      tc      rc\n",
    );
    for (id, p) in all.id.iter().zip(&all.x) {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(Error::Export(format!(
                "particle {id} has no finite position ({}, {})",
                p[0], p[1]
            )));
        }
        let _ = writeln!(
            out,
            "{:>8}{}{}{}{:>8}{:>8}",
            id + 1,
            e16(p[0]),
            e16(p[1]),
            e16(0.0),
            0,
            0
        );
    }
    out.push_str("*ELEMENT_SPH\n$#   nid     pid            mass\n");
    for ((id, pid), mass) in all.id.iter().zip(&parts.of_particle).zip(&all.mass) {
        if !(mass.is_finite() && *mass > 0.0) {
            return Err(Error::Export(format!(
                "particle {id} has mass {mass} (must be positive)"
            )));
        }
        let _ = writeln!(out, "{:>8}{:>8}{}", id + 1, pid, e16(*mass));
    }
    out.push_str("*END\n");
    Ok(deck.out)
}

/// Gather the layout on rank 0 and write the scene's deck to `path` as LS-DYNA keywords
/// (collective; every rank returns the same outcome).
pub fn write_keyword(comm: &dyn Comm, path: &Path, layout: &Layout, config: &Config) -> Result<()> {
    let all = gather(comm, layout);
    let outcome = if comm.rank() == 0 {
        keyword_text(&all, &layout.materials, config).and_then(|text| {
            std::fs::write(path, text).map_err(|source| Error::Write {
                path: path.to_path_buf(),
                source,
            })
        })
    } else {
        Ok(())
    };
    crate::parallel::agree(comm, outcome)
}
