//! The `[run]` table: time span, output, kernel, stabilisation and boundary conditions.

use super::scene::Scene;
use crate::geometry::Point;
use crate::kernel::KernelKind;
use crate::units::{Dim, Quantity};
use crate::Error;
use serde::Deserialize;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFile {
    pub end_time: Option<Quantity>,
    pub output_interval: Option<Quantity>,
    pub cfl: Option<f64>,
    pub kernel: Option<String>,
    pub h_over_dx: Option<f64>,
    /// Monaghan artificial viscosity coefficients.
    pub av_alpha: Option<f64>,
    pub av_beta: Option<f64>,
    /// Monaghan/Gray artificial stress coefficient ε (0 = off).
    pub artificial_stress: Option<f64>,
    /// XSPH velocity smoothing coefficient (0 = off).
    pub xsph: Option<f64>,
    pub kernel_correction: Option<bool>,
    /// Smoothing length of fluid particles (explosive products, air): "density" (the
    /// default), "expand" (follows the density where it falls, never shrinks) or "fixed".
    pub fluid_h: Option<String>,
    /// With `fluid_h = "density"` or `"expand"`: the largest fluid h over h_over_dx ×
    /// particles.spacing.
    pub fluid_h_max_ratio: Option<f64>,
    #[serde(default)]
    pub boundaries: Vec<BoundaryFile>,
    #[serde(default)]
    pub gauges: Vec<GaugeFile>,
    /// Re-balance strips when the largest strip exceeds the mean by this fraction.
    pub rebalance_threshold: Option<f64>,
    /// Stop when dt falls below this fraction of its first value.
    pub min_dt_fraction: Option<f64>,
    /// Multi-rate stepping: particles step every 2^k base steps, k ≤ this (0: single rate).
    pub time_levels: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundaryFile {
    pub side: String,
    pub kind: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaugeFile {
    pub name: String,
    pub at: [Quantity; 2],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
    Bottom,
    Top,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundaryKind {
    Free,
    Symmetry,
    Fixed,
    Absorbing,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundary {
    pub side: Side,
    pub kind: BoundaryKind,
    /// Coordinate of the domain edge on that side.
    pub position: f64,
}

#[derive(Clone, Debug)]
pub struct GaugeSpec {
    pub name: String,
    pub at: Point,
}

/// The largest `run.time_levels`: a particle steps at most 2^4 = 16 times less often than
/// the finest (a numerical bound: a graded layout's spacing rarely spans more than 16×).
pub const MAX_TIME_LEVEL: usize = 4;

/// The artificial stress ε a scene runs with unless `run.artificial_stress` says otherwise.
pub const DEFAULT_ARTIFICIAL_STRESS: f64 = 0.3;

/// Default cap of a fluid particle's h with `fluid_h = "density"`, over the base h: a plain
/// core of a quarter of the hole's diameter expands 16× in area to fill the hole (h × 4), and
/// 8 leaves room for the products that leave through cracks and notches (a numerical bound,
/// not a material constant).
pub const DEFAULT_FLUID_H_MAX_RATIO: f64 = 8.0;

/// How a fluid particle's smoothing length varies (`run.fluid_h`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FluidHMode {
    /// Every particle keeps its initial h.
    Fixed,
    /// h follows the density, h ∝ ρ^(−1/2), up to a cap (the default).
    Density,
    /// As `Density`, but h only grows: a compressed fluid keeps its h.
    Expand,
}

impl FluidHMode {
    /// The `run.fluid_h` value naming the mode.
    pub fn name(self) -> &'static str {
        match self {
            FluidHMode::Fixed => "fixed",
            FluidHMode::Density => "density",
            FluidHMode::Expand => "expand",
        }
    }

    fn parse(text: &str) -> Option<FluidHMode> {
        [FluidHMode::Fixed, FluidHMode::Density, FluidHMode::Expand]
            .into_iter()
            .find(|m| m.name() == text)
    }

    /// The fluid h rule of this mode with the cap `h_max` (m); `None` for fixed h.
    pub fn with_cap(self, h_max: f64) -> Option<FluidH> {
        match self {
            FluidHMode::Fixed => None,
            FluidHMode::Density => Some(FluidH {
                h_max,
                grow_only: false,
            }),
            FluidHMode::Expand => Some(FluidH {
                h_max,
                grow_only: true,
            }),
        }
    }
}

/// A fluid smoothing length that follows the density (`run.fluid_h = "density"` or
/// `"expand"`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidH {
    /// The largest h (m): `run.fluid_h_max_ratio` × the base h.
    pub h_max: f64,
    /// h only grows (`"expand"`): a compressed fluid keeps its h.
    pub grow_only: bool,
}
/// The SPH discretisation of a run: kernel, smoothing length and the coefficients of the
/// pair terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphParams {
    pub kernel: KernelKind,
    pub h_over_dx: f64,
    /// Monaghan artificial viscosity coefficients.
    pub av_alpha: f64,
    pub av_beta: f64,
    /// Monaghan/Gray artificial stress coefficient ε (exponent n = 4; 0 = off).
    pub artificial_stress: f64,
    /// XSPH velocity smoothing coefficient (0 = off).
    pub xsph: f64,
    pub kernel_correction: bool,
}

impl Default for SphParams {
    fn default() -> Self {
        SphParams {
            kernel: KernelKind::CubicSpline,
            h_over_dx: 1.2,
            av_alpha: 1.0,
            av_beta: 2.0,
            artificial_stress: DEFAULT_ARTIFICIAL_STRESS,
            xsph: 0.0,
            kernel_correction: false,
        }
    }
}

#[derive(Clone, Debug)]
pub struct RunConfig {
    pub end_time: f64,
    pub output_interval: f64,
    pub cfl: f64,
    pub sph: SphParams,
    /// With `Some`, a fluid particle's h follows its density, h ∝ ρ^(−1/2) (its support
    /// keeps the same mass as the products expand), up to its cap. `None`: h fixed. A config
    /// gets `Some` unless it says `fluid_h = "fixed"`; `RunConfig::default()` has `None` (the
    /// cap needs the spacing).
    pub fluid_h: Option<FluidH>,
    pub boundaries: Vec<Boundary>,
    pub gauges: Vec<GaugeSpec>,
    pub rebalance_threshold: f64,
    pub min_dt_fraction: f64,
    /// Multi-rate stepping (docs/solver.md, "Multi-rate stepping"): the largest step level, a
    /// particle at level k stepping every 2^k base steps; 0 steps every particle every step.
    pub time_levels: u8,
}

/// The defaults of every `[run]` key (the output interval: a tenth of the end time).
impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            end_time: 7e-4,
            output_interval: 7e-5,
            cfl: 0.3,
            sph: SphParams::default(),
            fluid_h: None,
            boundaries: Vec::new(),
            gauges: Vec::new(),
            rebalance_threshold: 0.1,
            min_dt_fraction: 0.1,
            time_levels: 0,
        }
    }
}

fn unit_interval(
    v: Option<f64>,
    default: f64,
    field: &str,
    lo: f64,
    hi: f64,
) -> Result<f64, Error> {
    let v = v.unwrap_or(default);
    if !(v.is_finite() && v >= lo && v <= hi) {
        return Err(Error::field(field, v, &format!("must lie in [{lo}, {hi}]")));
    }
    Ok(v)
}

/// `run.fluid_h` and `run.fluid_h_max_ratio` as the fluid h rule, its cap the ratio times
/// `base_h` (h_over_dx × particles.spacing).
fn fluid_h(f: &RunFile, base_h: f64) -> Result<Option<FluidH>, Error> {
    let ratio = || {
        unit_interval(
            f.fluid_h_max_ratio,
            DEFAULT_FLUID_H_MAX_RATIO,
            "run.fluid_h_max_ratio",
            1.0,
            32.0,
        )
    };
    let mode = match f.fluid_h.as_deref() {
        None => FluidHMode::Density,
        Some(text) => FluidHMode::parse(text).ok_or_else(|| {
            Error::field(
                "run.fluid_h",
                text,
                "must be \"density\", \"expand\" or \"fixed\"",
            )
        })?,
    };
    match mode {
        FluidHMode::Fixed => {
            if let Some(r) = f.fluid_h_max_ratio {
                return Err(Error::field(
                    "run.fluid_h_max_ratio",
                    r,
                    "needs run.fluid_h = \"density\" or \"expand\" (h is fixed)",
                ));
            }
            Ok(None)
        }
        _ => Ok(mode.with_cap(ratio()? * base_h)),
    }
}

impl RunConfig {
    pub fn from_file(f: Option<&RunFile>, scene: &Scene) -> Result<RunConfig, Error> {
        let empty = RunFile::default();
        let f = f.unwrap_or(&empty);
        let (d, sph) = (RunConfig::default(), SphParams::default());
        let end_time = match &f.end_time {
            Some(q) => q.positive("run.end_time", Dim::TIME)?,
            None => d.end_time,
        };
        let output_interval = match &f.output_interval {
            Some(q) => q.positive("run.output_interval", Dim::TIME)?,
            None => end_time / 10.0,
        };
        let kernel = match f.kernel.as_deref() {
            None => sph.kernel,
            Some("cubic" | "cubic_spline") => KernelKind::CubicSpline,
            Some("wendland" | "wendland_c2") => KernelKind::WendlandC2,
            Some(s) => {
                return Err(Error::field(
                    "run.kernel",
                    s,
                    "must be \"cubic\" or \"wendland\"",
                ))
            }
        };
        let (lo, hi) = scene.domain;
        let mut boundaries: Vec<Boundary> = Vec::new();
        for (i, b) in f.boundaries.iter().enumerate() {
            let (side, position) = match b.side.as_str() {
                "left" => (Side::Left, lo[0]),
                "right" => (Side::Right, hi[0]),
                "bottom" => (Side::Bottom, lo[1]),
                "top" => (Side::Top, hi[1]),
                s => {
                    return Err(Error::field(
                        &format!("run.boundaries[{i}].side"),
                        s,
                        "must be left, right, bottom or top",
                    ))
                }
            };
            let kind = match b.kind.as_str() {
                "free" => BoundaryKind::Free,
                "symmetry" => BoundaryKind::Symmetry,
                "fixed" => BoundaryKind::Fixed,
                "absorbing" => BoundaryKind::Absorbing,
                s => {
                    return Err(Error::field(
                        &format!("run.boundaries[{i}].kind"),
                        s,
                        "must be free, symmetry, fixed or absorbing",
                    ))
                }
            };
            if boundaries.iter().any(|o| o.side == side) {
                return Err(Error::field(
                    &format!("run.boundaries[{i}].side"),
                    &b.side,
                    "is given twice",
                ));
            }
            boundaries.push(Boundary {
                side,
                kind,
                position,
            });
        }
        let gauges = f
            .gauges
            .iter()
            .enumerate()
            .map(|(i, g)| {
                let at = [
                    g.at[0].si(&format!("run.gauges[{i}].at[0]"), Dim::LENGTH)?,
                    g.at[1].si(&format!("run.gauges[{i}].at[1]"), Dim::LENGTH)?,
                ];
                if at[0] < lo[0] || at[0] > hi[0] || at[1] < lo[1] || at[1] > hi[1] {
                    return Err(Error::field(
                        &format!("run.gauges[{i}].at"),
                        format!("({}, {}) m", at[0], at[1]),
                        "lies outside the domain",
                    ));
                }
                Ok(GaugeSpec {
                    name: g.name.clone(),
                    at,
                })
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let h_over_dx = unit_interval(f.h_over_dx, sph.h_over_dx, "run.h_over_dx", 0.8, 3.0)?;
        let xsph = unit_interval(f.xsph, sph.xsph, "run.xsph", 0.0, 1.0)?;
        let time_levels = time_levels(f.time_levels, xsph, "run.time_levels")?;
        Ok(RunConfig {
            end_time,
            output_interval,
            cfl: unit_interval(f.cfl, d.cfl, "run.cfl", 1e-3, 1.0)?,
            sph: SphParams {
                kernel,
                h_over_dx,
                av_alpha: unit_interval(f.av_alpha, sph.av_alpha, "run.av_alpha", 0.0, 10.0)?,
                av_beta: unit_interval(f.av_beta, sph.av_beta, "run.av_beta", 0.0, 10.0)?,
                artificial_stress: unit_interval(
                    f.artificial_stress,
                    sph.artificial_stress,
                    "run.artificial_stress",
                    0.0,
                    1.0,
                )?,
                xsph,
                kernel_correction: f.kernel_correction.unwrap_or(sph.kernel_correction),
            },
            fluid_h: fluid_h(f, h_over_dx * scene.particles.spacing)?,
            boundaries,
            gauges,
            rebalance_threshold: unit_interval(
                f.rebalance_threshold,
                d.rebalance_threshold,
                "run.rebalance_threshold",
                0.0,
                10.0,
            )?,
            min_dt_fraction: unit_interval(
                f.min_dt_fraction,
                d.min_dt_fraction,
                "run.min_dt_fraction",
                0.0,
                1.0,
            )?,
            time_levels,
        })
    }
}

/// `run.time_levels` (or the option `field`): a whole number in 0..=`MAX_LEVEL`; multi-rate
/// stepping drifts a particle between its own steps with its velocity alone, so it needs
/// `run.xsph = 0`.
pub fn time_levels(levels: Option<i64>, xsph: f64, field: &str) -> Result<u8, Error> {
    let max = MAX_TIME_LEVEL as i64;
    let Some(levels) = levels else {
        return Ok(0);
    };
    if !(0..=max).contains(&levels) {
        return Err(Error::field(
            field,
            levels,
            &format!("must be a whole number in 0..={max}"),
        ));
    }
    if levels > 0 && xsph > 0.0 {
        return Err(Error::field(
            field,
            levels,
            &format!("needs run.xsph = 0 (it is {xsph})"),
        ));
    }
    Ok(levels as u8)
}
