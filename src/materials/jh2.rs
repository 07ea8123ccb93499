//! Johnson–Holmquist-2 brittle rock (seed paper eqs. 10–17; LS-DYNA MAT_110 semantics).
//!
//! Strength σ* = σi* − D (σi* − σf*), intact σi* = A (P* + T*)^N (1 + C ln ε̇*), fractured
//! σf* = min(B P*^M (1 + C ln ε̇*), sfmax), all scaled by σ_HEL; P* = P / P_HEL, T* = T / P_HEL,
//! ε̇* = ε̇_eq / eps0 with the log term clamped at ≥ 0 below eps0. Plastic flow by radial
//! return; damage D = Σ Δεp / εpF, εpF = max(D1 (P* + T*)^D2, efmin). Pressure
//! K1 μ + K2 μ² + K3 μ³ (μ > 0) or K1 μ (μ ≤ 0), plus bulking ΔP. Tensile failure is one of
//! three readings ([`TensileFailure`], module `fracture`): AUTODYN's hydro limit (a pressure
//! below −T (1 − D) breaks the particle), LS-DYNA MAT_110's pressure floor, or Weibull flaws
//! with crack-speed-limited tensile damage. A crack carries no tension and no shear beyond its
//! fractured strength.

#[path = "jh2_table.rs"]
mod table;

pub use table::solve_mu_hel;

use super::fracture::{max_principal, FlawModel, FlawState, TensileFailure};
use super::tensor::{deviatoric_rate, elastic_trial, equivalent_rate, scale, von_mises};
use super::{History, InitContext, Material, PointState, StrainRate, HISTORY};

/// The history slots of a JH-2 particle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Jh2State {
    pub damage: f64,
    pub plastic_strain: f64,
    pub bulking_pressure: f64,
    /// 0 while intact; once the particle is a crack, the cause ([`BreakCause`] as f64).
    pub crack: f64,
}

/// What broke a JH-2 particle, kept in its `crack` history slot (any value > 0 is a crack).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BreakCause {
    /// Tension: the flaws' tensile damage reached 1, or the pressure fell below −T(1 − D)
    /// (`tensile_failure = "hydro"`, or `"pressure_floor"` with tensile erosion).
    Tension = 1,
    /// JH-2's damage D reached 1 (plastic strain over εpF: shear and crushing).
    Damage = 2,
    /// The plastic strain reached the erosion strain FS.
    Erosion = 3,
}

impl BreakCause {
    /// The cause a `crack` history value records (None while intact).
    pub fn of(crack: f64) -> Option<BreakCause> {
        [BreakCause::Tension, BreakCause::Damage, BreakCause::Erosion]
            .into_iter()
            .find(|&c| crack == c as u8 as f64)
    }
}

impl Jh2State {
    pub fn from_history(h: &History) -> Jh2State {
        Jh2State {
            damage: h[0],
            plastic_strain: h[1],
            bulking_pressure: h[2],
            crack: h[3],
        }
    }
    pub fn write(&self, h: &mut History) {
        h[0] = self.damage;
        h[1] = self.plastic_strain;
        h[2] = self.bulking_pressure;
        h[3] = self.crack;
    }
    pub fn is_crack(&self) -> bool {
        self.crack > 0.0
    }
}

const NAMES: [&str; 4] = ["damage", "plastic_strain", "bulking_pressure", "crack"];
const FLAW_NAMES: [&str; 10] = [
    "damage",
    "plastic_strain",
    "bulking_pressure",
    "crack",
    "tensile_damage",
    "active_flaws",
    "next_flaw_strain",
    "flaw_key",
    "flaw_kv",
    "grain_radius",
];

/// The HEL state of eqs. 16–17.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HelState {
    pub hel: f64,
    pub mu: f64,
    pub pressure: f64,
    pub sigma: f64,
}

#[derive(Clone, Debug)]
pub struct Jh2 {
    pub name: String,
    pub rho0: f64,
    pub shear: f64,
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    pub a: f64,
    pub n: f64,
    pub c: f64,
    pub b: f64,
    pub m: f64,
    pub sfmax: f64,
    /// Hydrostatic tensile limit (positive).
    pub t: f64,
    pub d1: f64,
    pub d2: f64,
    pub beta: f64,
    pub eps0: f64,
    /// Plastic strain at which a particle becomes a crack (LS-DYNA FS > 0), if any.
    pub fs: Option<f64>,
    /// LS-DYNA FS < 0 with the pressure floor: a trial pressure below −T (1 − D) erodes.
    pub tensile_erosion: bool,
    /// The reading of tensile failure.
    pub tensile: TensileFailure,
    /// Floor of the plastic strain to fracture.
    pub efmin: f64,
    /// HEL state used for normalisation (configured values where given, else derived).
    pub hel: HelState,
    /// HEL state derived from HEL, K1..K3 and G (eqs. 16–17).
    pub derived_hel: HelState,
    warnings: Vec<String>,
}

/// The point where `below` turns false on [lo, hi] (true at lo, false at hi), by `n` halvings.
pub(super) fn bisect(mut lo: f64, mut hi: f64, n: usize, below: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..n {
        let mid = 0.5 * (lo + hi);
        if below(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

impl Jh2 {
    /// The flaw model, if this material uses it.
    pub fn flaws(&self) -> Option<&FlawModel> {
        match &self.tensile {
            TensileFailure::Flaws(f) => Some(f),
            _ => None,
        }
    }

    /// Where a uniaxial-strain path (eq. 16's strain measure, reference rate) meets the intact
    /// strength surface, searched up to μ = 1: (μ, longitudinal stress), or `None`.
    pub fn uniaxial_strain_yield(&self) -> Option<(f64, f64)> {
        let excess = |mu: f64| {
            let q = 2.0 * self.shear * mu / (1.0 + mu);
            q - self.hel.sigma * self.intact_strength(self.eos(mu) / self.hel.pressure, 1.0)
        };
        let step = 1e-3;
        let mut hi = step;
        while excess(hi) < 0.0 {
            if hi >= 1.0 {
                return None;
            }
            hi += step;
        }
        let mu = bisect(hi - step, hi, 100, |mu| excess(mu) < 0.0);
        let q = 2.0 * self.shear * mu / (1.0 + mu);
        Some((mu, self.eos(mu) + 2.0 / 3.0 * q))
    }

    /// EOS pressure without bulking.
    pub fn eos(&self, mu: f64) -> f64 {
        if mu > 0.0 {
            self.k1 * mu + self.k2 * mu * mu + self.k3 * mu * mu * mu
        } else {
            self.k1 * mu
        }
    }

    /// 1 + C ln ε̇*, with ε̇* clamped at ≥ 1 (no weakening below the reference rate).
    pub fn rate_factor(&self, eq_rate: f64) -> f64 {
        1.0 + self.c * (eq_rate / self.eps0).max(1.0).ln()
    }

    /// Normalised intact strength σi* (eq. 11).
    pub fn intact_strength(&self, p_star: f64, rate_factor: f64) -> f64 {
        let x = p_star + self.t / self.hel.pressure;
        if x <= 0.0 {
            0.0
        } else {
            self.a * x.powf(self.n) * rate_factor
        }
    }

    /// Normalised fractured strength σf* (eq. 12), capped at sfmax.
    pub fn fractured_strength(&self, p_star: f64, rate_factor: f64) -> f64 {
        if p_star <= 0.0 {
            0.0
        } else {
            (self.b * p_star.powf(self.m) * rate_factor).min(self.sfmax)
        }
    }

    /// Current strength σ (Pa) at pressure p and damage D (eq. 10 × σ_HEL).
    pub fn strength(&self, p: f64, damage: f64, rate_factor: f64) -> f64 {
        let ps = p / self.hel.pressure;
        let si = self.intact_strength(ps, rate_factor);
        let sf = self.fractured_strength(ps, rate_factor);
        self.hel.sigma * (si - damage * (si - sf))
    }

    /// Plastic strain to fracture εpF (eq. 13) with the efmin floor.
    pub fn fracture_strain(&self, p: f64) -> f64 {
        let x = p / self.hel.pressure + self.t / self.hel.pressure;
        let ef = if x > 0.0 {
            self.d1 * x.powf(self.d2)
        } else {
            0.0
        };
        ef.max(self.efmin)
    }

    /// LS-DYNA's bulking update: the elastic energy released as the strength drops with damage
    /// goes into a pressure increment, ΔP' = −K1 μ + sqrt((K1 μ + ΔP)² + 2 β K1 ΔU). That root
    /// is continuous with ΔP only under net compression (K1 μ + ΔP ≥ 0); in net tension it would
    /// jump by 2 |K1 μ + ΔP| with no energy released, so there ΔP is left unchanged.
    pub fn bulking(&self, mu: f64, old: f64, released: f64) -> f64 {
        let k1mu = self.k1 * mu;
        if k1mu + old < 0.0 {
            return old;
        }
        -k1mu + ((k1mu + old).powi(2) + 2.0 * self.beta * self.k1 * released).sqrt()
    }

    fn bulk_modulus(&self, mu: f64) -> f64 {
        let slope = if mu > 0.0 {
            self.k1 + 2.0 * self.k2 * mu + 3.0 * self.k3 * mu * mu
        } else {
            self.k1
        };
        (1.0 + mu) * slope
    }

    fn break_particle(state: &mut Jh2State, cause: BreakCause) {
        state.damage = 1.0;
        state.crack = cause as u8 as f64;
    }
}

impl Material for Jh2 {
    fn name(&self) -> &str {
        &self.name
    }
    fn rho0(&self) -> f64 {
        self.rho0
    }
    fn update(&self, rate: &StrainRate, st: &mut PointState, history: &mut History) {
        let mut h = Jh2State::from_history(history);
        let flaws = self.flaws();
        let mut flaw = flaws.map(|_| FlawState::from_history(history));
        let tensile_damage = flaw.map_or(0.0, |f| f.tensile_damage);
        let mu = st.rho / self.rho0 - 1.0;
        let e = deviatoric_rate(rate.d);
        let rf = self.rate_factor(equivalent_rate(&e));
        let trial = elastic_trial(&st.s, &e, self.shear, rate.dt);

        let floor = -self.t * (1.0 - h.damage);
        let mut p = self.eos(mu) + h.bulking_pressure;
        match self.tensile {
            TensileFailure::Hydro => {
                if !h.is_crack() && p < floor {
                    Self::break_particle(&mut h, BreakCause::Tension);
                }
            }
            TensileFailure::PressureFloor => {
                if p < floor {
                    if self.tensile_erosion && !h.is_crack() {
                        Self::break_particle(&mut h, BreakCause::Tension);
                    }
                    p = floor;
                }
            }
            TensileFailure::Flaws(_) => {}
        }
        if h.is_crack() {
            p = p.max(0.0);
        }

        // The strength sees the larger of the shear damage and the tensile damage. With flaws,
        // the tensile side of the surface (its intercept at −T) is the flaws' business: below
        // p = 0 the surface is held at its p = 0 value, so intact rock stays elastic in tension
        // until its flaws break it, instead of flowing at p = −T.
        let p_surface = if flaws.is_some() { p.max(0.0) } else { p };
        let q = von_mises(&trial);
        let y = self
            .strength(p_surface, h.damage.max(tensile_damage), rf)
            .max(0.0);
        if q > y {
            st.s = if q > 0.0 { scale(&trial, y / q) } else { trial };
            let dep = (q - y) / (3.0 * self.shear);
            h.plastic_strain += dep;
            if !h.is_crack() {
                let ef = self.fracture_strain(p);
                // With flaws, tension (p < 0) is the flaws' to break: JH-2's damage grows only
                // under compression, where its εpF = D1 (P* + T*)^D2 was fitted.
                let d_new = if flaws.is_some() && p < 0.0 {
                    h.damage
                } else if ef > 0.0 {
                    (h.damage + dep / ef).min(1.0)
                } else {
                    1.0
                };
                let y_new = self
                    .strength(p_surface, d_new.max(tensile_damage), rf)
                    .max(0.0);
                let released = (y * y - y_new * y_new) / (6.0 * self.shear);
                if self.beta > 0.0 && released > 0.0 {
                    h.bulking_pressure = self.bulking(mu, h.bulking_pressure, released);
                }
                h.damage = d_new;
                if d_new >= 1.0 {
                    Self::break_particle(&mut h, BreakCause::Damage);
                } else if self.fs.is_some_and(|fs| h.plastic_strain >= fs) {
                    Self::break_particle(&mut h, BreakCause::Erosion);
                }
            }
        } else {
            st.s = trial;
        }
        // Bulking raised in this step acts at once; a crack still carries no tension.
        st.p = self.eos(mu) + h.bulking_pressure;
        if let (Some(model), Some(f)) = (flaws, flaw.as_mut()) {
            // Flaws open under the undamaged principal tension; the damage scales tension only.
            let d_t = model.update(f, max_principal(st.p, &st.s), rate.dt);
            if d_t >= 1.0 && !h.is_crack() {
                Self::break_particle(&mut h, BreakCause::Tension);
            }
            if st.p < 0.0 {
                st.p *= 1.0 - d_t;
            }
            f.write(history);
        } else if matches!(self.tensile, TensileFailure::PressureFloor) {
            st.p = st.p.max(-self.t * (1.0 - h.damage));
        }
        if h.is_crack() {
            st.p = st.p.max(0.0);
        }
        st.c = self.sound_speed(st.rho, st.e);
        h.write(history);
    }
    fn init_history(&self, ctx: &InitContext) -> History {
        let mut h = [0.0; HISTORY];
        if let Some(model) = self.flaws() {
            model.init(ctx.id, ctx.volume).write(&mut h);
        }
        h
    }
    fn history_names(&self) -> &'static [&'static str] {
        if self.flaws().is_some() {
            &FLAW_NAMES
        } else {
            &NAMES
        }
    }
    fn sound_speed(&self, rho: f64, _e: f64) -> f64 {
        let mu = rho / self.rho0 - 1.0;
        ((self.bulk_modulus(mu) + 4.0 / 3.0 * self.shear) / rho).sqrt()
    }
    fn shear_wave_speed(&self, rho: f64, _e: f64) -> f64 {
        (self.shear / rho).sqrt()
    }
    fn is_failed(&self, history: &History) -> bool {
        Jh2State::from_history(history).is_crack()
    }
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }
}
