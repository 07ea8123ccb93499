//! The generator on 1, 2 and 3 ranks (the built binary under mpirun) on configs/tiny.toml
//! and on a graded scene: the layouts must be bit-identical (equal digests of every particle's id, position, region
//! and volume bits) and so must every metric; the seam band has no outlier beyond the
//! interior's worst.

use std::path::PathBuf;
use std::time::Duration;

mod common;

fn run(ranks: usize, method: &str) -> serde_json::Value {
    run_with(ranks, method, &[])
}

fn run_with(ranks: usize, method: &str, extra: &[&std::ffi::OsStr]) -> serde_json::Value {
    run_config("configs/tiny.toml", ranks, method, extra)
}

fn run_config(
    config: &str,
    ranks: usize,
    method: &str,
    extra: &[&std::ffi::OsStr],
) -> serde_json::Value {
    let dir = std::env::temp_dir().join(format!("blastsph_gen_mpi_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stem = config.replace('/', "_");
    let json = dir.join(format!("{stem}_{method}_{ranks}.json"));
    let config = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(config);
    common::run(
        common::blastsph(ranks)
            .arg("generate")
            .arg(&config)
            .args(["--method", method, "--quiet", "--metrics-json"])
            .arg(&json)
            .args(extra),
        &format!("mpirun -n {ranks}"),
        Duration::from_secs(300),
    );
    serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
}

/// Everything but timing, rank count and the seam band.
fn comparable(m: &serde_json::Value) -> serde_json::Value {
    let mut m = m.clone();
    let o = m.as_object_mut().unwrap();
    for k in ["seconds", "ranks", "seam"] {
        o.remove(k);
    }
    m
}

#[test]
fn adaptive_layout_is_bit_identical_on_1_2_3_ranks() {
    let one = run(1, "adaptive");
    assert!(one["converged"].as_bool().unwrap());
    for ranks in [2, 3] {
        let many = run(ranks, "adaptive");
        assert_eq!(many["ranks"], ranks);
        assert_eq!(comparable(&one), comparable(&many), "{ranks} ranks differ");
        // Bit-identical to one rank means no seam can show; check the seam band is there
        // and has no kernel-sum or gradient outlier beyond the interior's worst.
        let seam = &many["seam"];
        let interior = &many["interior"];
        assert!(seam["particles"].as_u64().unwrap() > 50);
        for key in [
            "kernel_sum_err_max",
            "grad_consistency_max",
            "linear_grad_err_max",
        ] {
            let (s, i) = (seam[key].as_f64().unwrap(), interior[key].as_f64().unwrap());
            assert!(s <= i + 1e-12, "{key}: seam {s} > interior {i}");
        }
    }
}

/// The adaptive relaxation of a graded scene (tests/data/solver_small_graded.toml: 0.5 mm at
/// the wall to 2 mm): every spacing level and the ties where two levels meet must come out
/// the same on any number of strips.
#[test]
fn graded_adaptive_layout_is_bit_identical_on_1_2_3_ranks() {
    let config = "tests/data/solver_small_graded.toml";
    let one = run_config(config, 1, "adaptive", &[]);
    assert!(one["converged"].as_bool().unwrap());
    assert_eq!(one["levels"].as_array().unwrap().len(), 3);
    for ranks in [2, 3] {
        let many = run_config(config, ranks, "adaptive", &[]);
        assert_eq!(comparable(&one), comparable(&many), "{ranks} ranks differ");
    }
}

#[test]
fn lattice_layout_is_bit_identical_on_1_and_2_ranks() {
    let one = run(1, "lattice");
    let two = run(2, "lattice");
    assert_eq!(comparable(&one), comparable(&two));
}

#[test]
fn two_ranks_write_one_layout_file_with_every_particle() {
    let path = std::env::temp_dir().join(format!("blastsph_gen_{}.h5", std::process::id()));
    let m = run_with(2, "adaptive", &["-o".as_ref(), path.as_os_str()]);
    let (layout, info) =
        blastsph::io::read_layout(&blastsph::parallel::Serial, &path, |_| true).unwrap();
    assert_eq!(layout.len() as u64, m["particles"].as_u64().unwrap());
    assert_eq!(info.method, "adaptive");
    let mut ids = layout.id.clone();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), layout.len());
    std::fs::remove_file(&path).ok();
}
