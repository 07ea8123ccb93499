//! What stops a run early: a collapsing time step or a non-finite state, reported with the
//! particle that caused it.

use super::Simulation;
use crate::geometry::Point;
use crate::{Error, Result};

/// What stopped a run early.
#[derive(Clone, Debug)]
pub struct Breakdown {
    pub id: u64,
    pub position: Point,
    pub material: String,
    pub step: u64,
    pub reason: String,
    /// The particle's smoothing length (m).
    pub h: f64,
    /// What the particle's state suggests to change, when it names a setting.
    pub hint: Option<String>,
}

impl std::fmt::Display for Breakdown {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "{} at step {}: particle id {} at ({:.6e}, {:.6e}) m, material {}, h {:.3e} m",
            self.reason,
            self.step,
            self.id,
            self.position[0],
            self.position[1],
            self.material,
            self.h
        )?;
        match &self.hint {
            Some(hint) => write!(f, "; {hint}"),
            None => Ok(()),
        }
    }
}

/// The hint for a fluid particle whose density-following h sits at its cap: the products
/// have rarefied further than h may follow, so its few remaining neighbours run off and its
/// density and acceleration (p/ρ²) diverge.
fn cap_hint(cap: f64) -> String {
    format!(
        "its smoothing length is at the fluid h cap ({:.3} mm, run.fluid_h_max_ratio x the \
         base h): the products rarefied further than h may follow; raise \
         run.fluid_h_max_ratio (docs/solver.md, \"Fluid smoothing length\")",
        1e3 * cap
    )
}

/// The hint for a fluid particle whose density-following h has shrunk below the smallest h
/// of the layout: compressed (the air of a gap against the wall), it has taken the step down
/// with its h.
fn compression_hint(h_layout_min: f64) -> String {
    format!(
        "its smoothing length shrank with the fluid's compression below the smallest h of the \
         layout ({:.3} mm), and the step with it; with run.fluid_h = \"expand\" a compressed \
         fluid keeps its h (docs/solver.md, \"Fluid smoothing length\")",
        1e3 * h_layout_min
    )
}

impl Simulation<'_> {
    /// Stop when dt collapses, naming the particle that limits it.
    pub(super) fn check_dt(&self, dt: f64, mine: bool, i: usize) -> Result<()> {
        if dt.is_finite() && dt > 0.0 && dt >= self.run.min_dt_fraction * self.dt_first {
            return Ok(());
        }
        let reason = format!(
            "time step {dt:.3e} s fell below {} of its first value {:.3e} s",
            self.run.min_dt_fraction, self.dt_first
        );
        Err(Error::Breakdown(Box::new(self.breakdown(mine, i, &reason))))
    }

    pub(super) fn check_finite(&self) -> Result<()> {
        let st = &self.state;
        let bad = (0..st.owned).find(|&i| {
            let vals = [
                st.x[i][0], st.x[i][1], st.v[i][0], st.v[i][1], st.rho[i], st.e[i], st.p[i],
                st.c[i], st.s[i][0], st.s[i][1], st.s[i][2], st.s[i][3],
            ];
            !vals.iter().all(|v| v.is_finite()) || st.rho[i] <= 0.0
        });
        let any = self.comm.max_f64(if bad.is_some() { 1.0 } else { 0.0 });
        if any == 0.0 {
            return Ok(());
        }
        let b = self.breakdown(
            bad.is_some(),
            bad.unwrap_or(0),
            "non-finite state (NaN/Inf) or non-positive density",
        );
        Err(Error::Breakdown(Box::new(b)))
    }

    /// Name the offending particle: the lowest-ranked rank that has one reports it to all.
    fn breakdown(&self, mine: bool, i: usize, reason: &str) -> Breakdown {
        let reporter = self.comm.min_f64(if mine {
            self.comm.rank() as f64
        } else {
            f64::INFINITY
        });
        let st = &self.state;
        let local = if mine && reporter == self.comm.rank() as f64 {
            vec![
                f64::from_bits(st.id[i]),
                st.x[i][0],
                st.x[i][1],
                st.material[i] as f64,
                st.h[i],
            ]
        } else {
            Vec::new()
        };
        let all = self.comm.all_gather_f64(&local);
        let rec = all
            .into_iter()
            .find(|r| !r.is_empty())
            .unwrap_or(vec![0.0; 5]);
        let material = self.materials.get(rec[3] as usize);
        let at_cap = |f: crate::config::FluidH| rec[4] >= f.h_max * (1.0 - 1e-12);
        let fluid = material.is_some_and(|m| m.is_fluid());
        let hint = match self.run.fluid_h {
            Some(f) if fluid && at_cap(f) => Some(cap_hint(f.h_max)),
            Some(f) if fluid && !f.grow_only && rec[4] < self.h_layout_min * (1.0 - 1e-12) => {
                Some(compression_hint(self.h_layout_min))
            }
            _ => None,
        };
        Breakdown {
            id: rec[0].to_bits(),
            position: [rec[1], rec[2]],
            material: self
                .materials
                .get(rec[3] as usize)
                .map(|m| m.name().to_string())
                .unwrap_or_default(),
            step: self.step,
            reason: reason.to_string(),
            h: rec[4],
            hint,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_report_names_the_particle_its_h_and_the_hint() {
        let mut b = Breakdown {
            id: 67791,
            position: [3.0e-3, -1.1e-3],
            material: "emulsion".into(),
            step: 451,
            reason: "time step fell".into(),
            h: 4.8e-3,
            hint: None,
        };
        let plain = b.to_string();
        assert!(
            plain.ends_with("material emulsion, h 4.800e-3 m"),
            "{plain}"
        );
        b.hint = Some(cap_hint(4.8e-3));
        let hinted = b.to_string();
        assert!(
            hinted.starts_with(&plain)
                && hinted.contains("4.800 mm")
                && hinted.contains("raise run.fluid_h_max_ratio"),
            "{hinted}"
        );
        b.hint = Some(compression_hint(1.2e-3));
        let hinted = b.to_string();
        assert!(
            hinted.contains("1.200 mm") && hinted.contains("run.fluid_h = \"expand\""),
            "{hinted}"
        );
    }
}
