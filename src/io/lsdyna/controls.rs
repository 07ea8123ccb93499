//! Run cards: *CONTROL_*, *INITIAL_DETONATION, *DATABASE_* and the domain sides.
//!
//! Field layouts: LS-DYNA Keyword User's Manual Vol. I (the *CONTROL, *INITIAL, *DATABASE,
//! *BOUNDARY and *SET chapters), as ansys-dyna-core's keyword classes transcribe them.

use super::{Deck, Field::*, Gathered};
use crate::config::{BoundaryKind, Config, Side};
use crate::kernel::KernelKind;
use crate::Result;
use std::fmt::Write as _;

/// Node set id of the fixed layers' nodes (the deck's only set).
const FIXED_SET: i64 = 1;

/// *CONTROL_TERMINATION, *CONTROL_TIMESTEP, *CONTROL_SPH.
pub(super) fn control_cards(deck: &mut Deck, config: &Config) -> Result<()> {
    let run = &config.run;
    // ENDTIM ENDCYC DTMIN ENDENG ENDMAS NOSOL. DTMIN: stop once the step falls below this
    // fraction of the first, as run.min_dt_fraction does (ERODE = 0 below: stop, not erode).
    deck.keyword("CONTROL_TERMINATION", "run.end_time, run.min_dt_fraction");
    deck.card(
        &["endtim", "endcyc", "dtmin", "endeng", "endmas", "nosol"],
        &[
            R(run.end_time),
            I(0),
            R(run.min_dt_fraction),
            R(0.0),
            R(1e8),
            I(0),
        ],
    )?;
    // DTINIT TSSFAC ISDO TSLIMT DT2MS LCTM ERODE MS1ST; TSSFAC = the run's CFL number (LS-DYNA's
    // SPH step is its own CFL estimate, so the two steps are alike, not equal).
    deck.keyword("CONTROL_TIMESTEP", "run.cfl");
    deck.card(
        &[
            "dtinit", "tssfac", "isdo", "tslimt", "dt2ms", "lctm", "erode", "ms1st",
        ],
        &[R(0.0), R(run.cfl), I(0), R(0.0), R(0.0), I(0), I(0), I(0)],
    )?;
    // Card 1 NCBS BOXID DT IDIM NMNEIGH FORM START MAXV: IDIM = 2 is 2-D plane strain; FORM = 1
    // (renormalisation) when the run corrects its velocity gradients, else 0 (the default).
    // Card 2 CONT DERIV INI ISHOW IEROD ICONT IAVIS ISYMP: IEROD = 0 keeps failed particles
    // active (the code keeps cracks and burnt products); IAVIS = 0 Monaghan viscosity.
    let form = if run.sph.kernel_correction { 1 } else { 0 };
    deck.keyword("CONTROL_SPH", "run.kernel_correction");
    deck.comment(&format!(
        "not mapped: av_alpha = {}, av_beta = {} (LS-DYNA's SPH viscosity keeps its\n\
         *CONTROL_BULK_VISCOSITY defaults), artificial_stress = {}, xsph = {}",
        run.sph.av_alpha, run.sph.av_beta, run.sph.artificial_stress, run.sph.xsph
    ));
    deck.card(
        &[
            "ncbs", "boxid", "dt", "idim", "nmneigh", "form", "start", "maxv",
        ],
        &[I(1), I(0), R(1e20), I(2), I(150), I(form), R(0.0), R(1e15)],
    )?;
    deck.card(
        &[
            "cont", "deriv", "ini", "ishow", "ierod", "icont", "iavis", "isymp",
        ],
        &[I(0), I(0), I(0), I(0), I(0), I(0), I(0), I(100)],
    )
}

/// SPHKERN of *SECTION_SPH (0: the cubic spline) and what did not map. LS-DYNA has no
/// Wendland kernel: a Wendland run is written with the cubic spline, and the deck says so.
pub(super) fn sphkern(config: &Config) -> (i64, Option<&'static str>) {
    match config.run.sph.kernel {
        KernelKind::CubicSpline => (0, None),
        KernelKind::WendlandC2 => (
            0,
            Some(
                "not mapped: run.kernel = \"wendland\" (LS-DYNA has no Wendland C2 kernel; \
                 SPHKERN = 0, the cubic spline)",
            ),
        ),
    }
}

/// *INITIAL_DETONATION per detonation point of each charged hole: PID X Y Z LT, PID the part
/// of that hole's explosive and LT the hole's delay. LS-DYNA's programmed burn lights a
/// particle of the part at LT + distance / D from the point (the earliest of several points,
/// by our reading), as the code's does.
pub(super) fn detonation_cards(
    deck: &mut Deck,
    config: &Config,
    hole_part: &[Option<usize>],
) -> Result<()> {
    for (h, hole) in config.scene.holes.iter().enumerate() {
        let Some(pid) = hole_part.get(h).copied().flatten() else {
            continue;
        };
        for (k, p) in hole.detonation_points.iter().enumerate() {
            deck.keyword("INITIAL_DETONATION", &format!("holes[{h}]"));
            let delay = super::f10(hole.delay);
            deck.comment(&format!(
                "hole {h}, detonation point {k}, delay {} s",
                delay.trim()
            ));
            deck.card(
                &["pid", "x", "y", "z", "lt"],
                &[I(pid as i64), R(p[0]), R(p[1]), R(0.0), R(hole.delay)],
            )?;
        }
    }
    Ok(())
}

/// The particle nearest to `at` (ties to the lower id, as the solver's gauges pick).
fn nearest(all: &Gathered, at: [f64; 2]) -> Option<u64> {
    let mut best: Option<(f64, u64)> = None;
    for (id, p) in all.id.iter().zip(&all.x) {
        let d = (p[0] - at[0]).powi(2) + (p[1] - at[1]).powi(2);
        if best.is_none_or(|(bd, bid)| d < bd || (d == bd && *id < bid)) {
            best = Some((d, *id));
        }
    }
    best.map(|(_, id)| id)
}

/// The output interval of the ASCII histories: a hundredth of the snapshot interval (the
/// code records its series every step).
pub(super) fn history_interval(config: &Config) -> f64 {
    config.run.output_interval / 100.0
}

/// *DATABASE_BINARY_D3PLOT at the output interval (the snapshots); *DATABASE_GLSTAT and
/// *DATABASE_MATSUM (the totals: energies, momentum, mass); per gauge, the particle nearest its
/// point (as the solver picks it) as *DATABASE_HISTORY_NODE_ID (nodout: velocity, with the
/// gauge's name) and *DATABASE_HISTORY_SPH (sphout: stresses, von Mises).
pub(super) fn database_cards(deck: &mut Deck, config: &Config, all: &Gathered) -> Result<()> {
    let run = &config.run;
    let dt = history_interval(config);
    deck.keyword("DATABASE_BINARY_D3PLOT", "run.output_interval");
    deck.card(
        &["dt", "lcdt", "beam", "npltc", "psetid"],
        &[R(run.output_interval), I(0), I(0), I(0), I(0)],
    )?;
    // DT BINARY LCUR IOOPT; BINARY = 1: the ASCII file.
    let ascii = ["dt", "binary", "lcur", "ioopt"];
    for keyword in ["DATABASE_GLSTAT", "DATABASE_MATSUM"] {
        deck.keyword(keyword, "run.output_interval");
        deck.card(&ascii, &[R(dt), I(1), I(0), I(1)])?;
    }
    if run.gauges.is_empty() {
        return Ok(());
    }
    let gauges: Vec<(String, i64)> = run
        .gauges
        .iter()
        .filter_map(|g| nearest(all, g.at).map(|id| (g.name.clone(), id as i64 + 1)))
        .collect();
    for keyword in ["DATABASE_NODOUT", "DATABASE_SPHOUT"] {
        deck.keyword(keyword, "run.gauges");
        deck.card(&ascii, &[R(dt), I(1), I(0), I(1)])?;
    }
    for (i, (name, nid)) in gauges.iter().enumerate() {
        deck.keyword("DATABASE_HISTORY_NODE_ID", &format!("run.gauges[{i}]"));
        deck.comment(&format!("gauge {name}: node and SPH element {nid}"));
        let _ = writeln!(deck.out, "$#     id1 heading\n{nid:>10}{}", heading(name));
    }
    // Up to 8 element ids (I10) per card; one keyword per card.
    for chunk in gauges.chunks(8) {
        deck.keyword("DATABASE_HISTORY_SPH", "run.gauges");
        let names: Vec<String> = (1..=chunk.len()).map(|i| format!("id{i}")).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let values: Vec<_> = chunk.iter().map(|(_, eid)| I(*eid)).collect();
        deck.card(&names, &values)?;
    }
    Ok(())
}

/// A 70-column heading field.
fn heading(name: &str) -> String {
    name.chars().filter(|c| !c.is_control()).take(70).collect()
}

/// The domain sides. Absorbing: *BOUNDARY_SPH_NON_REFLECTING (LS-DYNA's non-reflecting plane
/// for SPH; the code's are Lysmer–Kuhlemeyer dashpots on the outer layer). Symmetry:
/// *BOUNDARY_SPH_SYMMETRY_PLANE (mirror ghosts, as the code's). Both: VTX VTY VTZ (tail, on the
/// plane) VHX VHY VHZ (head, inside the body). Fixed: the nodes within one kernel support (2h,
/// h = h/dx × dx) of the side, as the code marks them, in *SET_NODE_LIST held by
/// *BOUNDARY_SPC_SET (all translations). Free sides need no card.
pub(super) fn boundary_cards(deck: &mut Deck, config: &Config, all: &Gathered) -> Result<()> {
    let (lo, hi) = config.scene.domain;
    let mid = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let reach = (hi[0] - lo[0]).min(hi[1] - lo[1]) / 2.0;
    let mut fixed: Vec<i64> = Vec::new();
    for (i, b) in config.run.boundaries.iter().enumerate() {
        let (axis, outward) = match b.side {
            Side::Left => (0, -1.0),
            Side::Right => (0, 1.0),
            Side::Bottom => (1, -1.0),
            Side::Top => (1, 1.0),
        };
        let keyword = match b.kind {
            BoundaryKind::Absorbing => "BOUNDARY_SPH_NON_REFLECTING",
            BoundaryKind::Symmetry => "BOUNDARY_SPH_SYMMETRY_PLANE",
            BoundaryKind::Fixed => {
                for (k, (id, p)) in all.id.iter().zip(&all.x).enumerate() {
                    let depth = outward * (b.position - p[axis]);
                    if depth < 2.0 * config.run.sph.h_over_dx * all.spacing[k] {
                        fixed.push(*id as i64 + 1);
                    }
                }
                continue;
            }
            BoundaryKind::Free => continue,
        };
        let mut tail = mid;
        tail[axis] = b.position;
        let mut head = tail;
        head[axis] -= outward * reach;
        deck.keyword(keyword, &format!("run.boundaries[{i}]"));
        deck.comment(&format!("{:?} side", b.side));
        deck.card(
            &["vtx", "vty", "vtz", "vhx", "vhy", "vhz"],
            &[
                R(tail[0]),
                R(tail[1]),
                R(0.0),
                R(head[0]),
                R(head[1]),
                R(0.0),
            ],
        )?;
    }
    if fixed.is_empty() {
        return Ok(());
    }
    fixed.sort_unstable();
    fixed.dedup();
    deck.keyword("SET_NODE_LIST", "run.boundaries (fixed)");
    deck.comment(&format!("{} nodes of the fixed layers", fixed.len()));
    deck.card(
        &["sid", "da1", "da2", "da3", "da4"],
        &[I(FIXED_SET), R(0.0), R(0.0), R(0.0), R(0.0)],
    )?;
    for (k, chunk) in fixed.chunks(8).enumerate() {
        let names: Vec<String> = (1..=chunk.len()).map(|i| format!("nid{i}")).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let values: Vec<_> = chunk.iter().map(|&n| I(n)).collect();
        if k == 0 {
            deck.card(&names, &values)?;
        } else {
            deck.row(&names, &values)?;
        }
    }
    deck.keyword("BOUNDARY_SPC_SET", "run.boundaries (fixed)");
    deck.card(
        &[
            "nsid", "cid", "dofx", "dofy", "dofz", "dofrx", "dofry", "dofrz",
        ],
        &[I(FIXED_SET), I(0), I(1), I(1), I(1), I(0), I(0), I(0)],
    )
}
