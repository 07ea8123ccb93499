//! The metrics as reported: the structs written to JSON and their plain-text table.

use crate::generation::GenerationReport;
use serde::Serialize;

#[derive(Clone, Debug, Default, Serialize)]
pub struct BandMetrics {
    pub particles: u64,
    pub nn_mean_over_dx: f64,
    pub nn_cv: f64,
    pub kernel_sum_err_max: f64,
    pub kernel_sum_err_rms: f64,
    pub grad_consistency_max: f64,
    /// |Σ_j V_j W_ij − 1| with j over every material's particles.
    pub mixed_kernel_sum_err_max: f64,
    pub mixed_kernel_sum_err_rms: f64,
    pub linear_grad_err_max: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct RegionMetrics {
    pub name: String,
    pub material: String,
    pub particles: u64,
    pub area: f64,
    pub volume_sum: f64,
    /// (Σ V − area) / area.
    pub area_error: f64,
    pub outer_layer_particles: u64,
    /// Distance of the outermost layer from the region's surface, over dx (target 0.5).
    pub outer_distance_mean_over_dx: f64,
    pub outer_distance_min_over_dx: f64,
    pub outer_distance_max_over_dx: f64,
}

/// One spacing level of a graded layout.
#[derive(Clone, Debug, Default, Serialize)]
pub struct LevelMetrics {
    pub spacing: f64,
    /// The level's particles outside the free-surface band (lengths over the spacing).
    pub band: BandMetrics,
    /// Triangles whose vertices all have this spacing.
    pub triangles: u64,
    /// None without triangles.
    pub triangle_quality_min: Option<f64>,
    /// Edge-length CV of those triangles, lengths over the spacing.
    pub edge_cv: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Metrics {
    pub particles: u64,
    pub method: String,
    pub iterations: usize,
    pub converged: bool,
    pub seconds: f64,
    pub ranks: usize,
    pub spacing: f64,
    pub kernel: String,
    pub h_over_dx: f64,
    pub regions: Vec<RegionMetrics>,
    pub interior: BandMetrics,
    pub boundary: BandMetrics,
    pub free_surface: BandMetrics,
    pub seam: Option<BandMetrics>,
    pub triangles: u64,
    pub triangle_quality_min: f64,
    pub triangle_quality_mean: f64,
    pub edge_cv: f64,
    /// Per spacing level, coarsest first (graded layouts only; empty with one spacing).
    pub levels: Vec<LevelMetrics>,
    /// Triangles joining two spacings, and their worst quality (none with one spacing).
    pub transition_triangles: u64,
    pub transition_quality_min: Option<f64>,
    /// Order-independent digest of every particle's (id, x, y, region, volume) bits: equal
    /// digests on different rank counts mean bit-identical layouts.
    pub layout_digest: String,
}

impl BandMetrics {
    /// The table cells a band and a level share: particles, nn, its CV, kernel sums, gradient.
    fn cells(&self) -> String {
        format!(
            "{:>10} {:>7.4} {:>8.4} {:>9.2e} {:>9.2e} {:>10.2e}",
            self.particles,
            self.nn_mean_over_dx,
            self.nn_cv,
            self.kernel_sum_err_max,
            self.kernel_sum_err_rms,
            self.grad_consistency_max
        )
    }
}

impl Metrics {
    /// Take method, iterations and timing from the generation report.
    pub fn record(&mut self, report: &GenerationReport) {
        self.method = report.method.name().to_string();
        self.iterations = report.iterations;
        self.converged = report.converged;
        self.seconds = report.seconds;
    }

    /// A plain-text table of the metrics.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{} particles, {} layout, {} iterations{}, {:.2} s on {} rank(s); dx = {} mm, {:?} kernel, h/dx = {}\n",
            self.particles,
            self.method,
            self.iterations,
            if self.converged { "" } else { " (NOT converged)" },
            self.seconds,
            self.ranks,
            self.spacing * 1e3,
            self.kernel,
            self.h_over_dx
        );
        s += "band          particles   nn/dx    nn_cv   ksum_max  ksum_rms  grad_cons  lin_grad  mixed_ksum_max\n";
        let mut bands = vec![
            ("interior", &self.interior),
            ("boundary", &self.boundary),
            ("free_surface", &self.free_surface),
        ];
        if let Some(seam) = &self.seam {
            bands.push(("seam", seam));
        }
        for (name, b) in bands {
            s += &format!(
                "{name:<12} {} {:>9.2e} {:>15.2e}\n",
                b.cells(),
                b.linear_grad_err_max,
                b.mixed_kernel_sum_err_max
            );
        }
        s += "region        material    particles  area_error  outer/dx mean   min    max\n";
        for r in &self.regions {
            s += &format!(
                "{:<13} {:<10} {:>10} {:>10.2e} {:>14.4} {:>6.3} {:>6.3}\n",
                r.name,
                r.material,
                r.particles,
                r.area_error,
                r.outer_distance_mean_over_dx,
                r.outer_distance_min_over_dx,
                r.outer_distance_max_over_dx
            );
        }
        s += &format!(
            "triangles {}: quality min {:.4} mean {:.4}; edge length CV {:.4}\n",
            self.triangles, self.triangle_quality_min, self.triangle_quality_mean, self.edge_cv
        );
        if !self.levels.is_empty() {
            s += "level (mm)    particles   nn/s    nn_cv   ksum_max  ksum_rms  grad_cons  triangles  q_min   edge_cv\n";
            for l in &self.levels {
                s += &format!(
                    "{:<12} {} {:>10} {:>7.4} {:>8.4}\n",
                    l.spacing * 1e3,
                    l.band.cells(),
                    l.triangles,
                    l.triangle_quality_min.unwrap_or(f64::NAN),
                    l.edge_cv
                );
            }
            s += &format!(
                "triangles joining two spacings {}: quality min {:.4}\n",
                self.transition_triangles,
                self.transition_quality_min.unwrap_or(f64::NAN)
            );
        }
        s
    }
}
