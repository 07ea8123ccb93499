//! Parallel HDF5 round trips under `mpirun -n 1` and `-n 2`.
//!
//! The `#[ignore]`d `mpi_child` test is the MPI program: the outer tests start this very test
//! executable under mpirun with `--ignored --exact mpi_child`, then compare what the runs
//! wrote on different rank counts (layout rows sorted by id, LS-DYNA files byte for byte).

use blastsph::config::Config;
use blastsph::io::{
    read_layout, read_series, read_snapshot, snapshot_count, write_keyword, write_layout, Column,
    LayoutInfo, RunFile,
};
use blastsph::layout::Layout;
use blastsph::parallel::{Comm, MpiComm, Serial};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

mod common;

const GLOBAL: u64 = 57;

/// The global layout: particle `i` sits at a scrambled place, so ids are out of x order.
fn global_particle(i: u64) -> ([f64; 2], u16, f64) {
    let k = (i * 23) % GLOBAL;
    let x = [k as f64 * 1e-3, (i % 5) as f64 * 1e-3];
    (x, (i % 3) as u16, 1e-3 * (1.0 + i as f64 / 10.0))
}

/// The particles of rank `rank` when the x range is cut into `size` strips.
fn strip_layout(rank: usize, size: usize) -> Layout {
    let width = GLOBAL as f64 * 1e-3 / size as f64;
    let mut layout = Layout {
        materials: vec!["granite".into(), "pvc".into(), "emulsion".into()],
        ..Layout::default()
    };
    for i in 0..GLOBAL {
        let (x, material, mass) = global_particle(i);
        if ((x[0] / width) as usize).min(size - 1) != rank {
            continue;
        }
        layout.id.push(i);
        layout.x.push(x);
        layout.region.push(material);
        layout.material.push(material);
        layout.volume.push(mass / 2700.0);
        layout.mass.push(mass);
        layout.spacing.push(1e-3);
    }
    layout
}

fn info(size: usize) -> LayoutInfo {
    LayoutInfo {
        config_text: "[scene]\nname = \"io\"\n".into(),
        method: "lattice".into(),
        metrics_json: format!(r#"{{"particles": {GLOBAL}}}"#),
        strips_edges: vec![0.0; size + 1],
        regions: vec!["rock".into(), "tube".into(), "explosive".into()],
        scene: "particles.spacing = 0.001 m".into(),
    }
}

/// One particle's row: id, x, region, material, volume, mass, spacing.
type Row = (u64, [f64; 2], u16, u16, f64, f64, f64);

fn sorted_by_id(layout: &Layout) -> Vec<Row> {
    let mut rows: Vec<_> = (0..layout.len())
        .map(|i| {
            (
                layout.id[i],
                layout.x[i],
                layout.region[i],
                layout.material[i],
                layout.volume[i],
                layout.mass[i],
                layout.spacing[i],
            )
        })
        .collect();
    rows.sort_by_key(|r| r.0);
    rows
}

/// Exercise every collective reader and writer on `comm`; panics on a mismatch.
fn exercise(comm: &dyn Comm, dir: &Path) {
    let (rank, size) = (comm.rank(), comm.size());
    let mine = strip_layout(rank, size);
    let whole = strip_layout(0, 1);
    let layout_path = dir.join("layout.h5");
    write_layout(comm, &layout_path, &mine, &info(size)).unwrap();

    // Everyone reads everything back.
    let (all, back_info) = read_layout(comm, &layout_path, |_| true).unwrap();
    assert_eq!(sorted_by_id(&all), sorted_by_id(&whole));
    assert_eq!(back_info, info(size));

    // A different cut (by y) than the writer's: the kept rows are exactly those selected.
    let keep = |p: [f64; 2]| ((p[1] * 1e3).round() as usize) % size == rank;
    let (part, _) = read_layout(comm, &layout_path, keep).unwrap();
    let expected: Vec<_> = sorted_by_id(&whole)
        .into_iter()
        .filter(|r| keep(r.1))
        .collect();
    assert_eq!(sorted_by_id(&part), expected);
    let kept_total = comm.sum_u64(&[part.len() as u64])[0];
    assert_eq!(kept_total, GLOBAL);

    // All rows on rank 0: the other ranks write and read with empty selections.
    let lopsided = if rank == 0 {
        whole.clone()
    } else {
        Layout {
            materials: whole.materials.clone(),
            ..Layout::default()
        }
    };
    let lopsided_path = dir.join("lopsided.h5");
    write_layout(comm, &lopsided_path, &lopsided, &info(size)).unwrap();
    let (back, _) = read_layout(comm, &lopsided_path, |_| rank == size - 1).unwrap();
    assert_eq!(
        back.len(),
        if rank == size - 1 { GLOBAL as usize } else { 0 }
    );

    write_keyword(comm, &dir.join("layout.k"), &mine, &tiny_config()).unwrap();

    // A refusal on one rank reaches every rank (instead of leaving them in a collective).
    let mut broken = mine.clone();
    if rank == size - 1 {
        broken.mass.push(1.0);
    }
    assert!(write_layout(comm, &dir.join("broken.h5"), &broken, &info(size)).is_err());

    // Run file: two snapshots, a series, then a restart appends a third.
    let run_path = dir.join("run.h5");
    let owner = vec![rank as i32; mine.len()];
    let stress: Vec<[f64; 4]> = mine.mass.iter().map(|&m| [m, -m, 0.5 * m, 0.0]).collect();
    let snapshot = |run: &mut RunFile, index: usize| {
        let t = index as f64 * 1e-5;
        let rho: Vec<f64> = mine.mass.iter().map(|m| m * 1e6 + t).collect();
        let columns = [
            Column::new("id", "1", &mine.id),
            Column::new("x", "m", &mine.x),
            Column::new("rho", "kg/m^3", &rho),
            Column::new("stress", "Pa", &stress),
            Column::new("owner", "1", &owner),
        ];
        run.write_snapshot(comm, index, t, 10 * index as u64, &columns)
            .unwrap();
        let rows: Vec<Vec<f64>> = (0..=index)
            .map(|k| vec![k as f64 * 1e-5, 1.0 + k as f64])
            .collect();
        // The rows of the earlier snapshots are in the file: only the new one is written.
        run.write_series(
            comm,
            "totals",
            &[("time", "s"), ("mass", "kg/m")],
            &rows,
            index,
        )
        .unwrap();
    };
    {
        let mut run = RunFile::create(comm, &run_path, &[("config", "[run]".into())]).unwrap();
        snapshot(&mut run, 0);
        snapshot(&mut run, 1);
        // Rank 0's rows are what counts; a wrong row length fails on all ranks.
        let bad = run.write_series(
            comm,
            "bad",
            &[("time", "s"), ("mass", "kg/m")],
            &[vec![0.0]],
            0,
        );
        assert!(bad.is_err());
    }
    {
        let mut run = RunFile::open_append(comm, &run_path).unwrap();
        assert_eq!(run.snapshot_count(), 2);
        snapshot(&mut run, 2);
    }
    assert_eq!(snapshot_count(comm, &run_path).unwrap(), 3);
    let last = read_snapshot(comm, &run_path, None, |_| true).unwrap();
    assert_eq!((last.index, last.step), (2, 20));
    let mut ids: Vec<(u64, f64, i32)> = last
        .values::<u64>("id")
        .unwrap()
        .iter()
        .zip(last.values::<f64>("rho").unwrap())
        .zip(last.values::<i32>("owner").unwrap())
        .map(|((&i, &r), &o)| (i, r, o))
        .collect();
    ids.sort_by_key(|r| r.0);
    let wanted: Vec<(u64, f64, i32)> = (0..GLOBAL)
        .map(|i| {
            let (x, _, m) = global_particle(i);
            let width = GLOBAL as f64 * 1e-3 / size as f64;
            let owner = ((x[0] / width) as usize).min(size - 1) as i32;
            (i, m * 1e6 + 2e-5, owner)
        })
        .collect();
    assert_eq!(ids, wanted);
    let series = read_series(comm, &run_path, "totals").unwrap();
    assert_eq!(series.rows.len(), 3);
    assert_eq!(series.rows[2], vec![2e-5, 3.0]);

    // Compressed: collective writes through the deflate filter read back the same.
    let packed_path = dir.join("packed.h5");
    {
        let mut run = RunFile::create_compressed(comm, &packed_path, &[], Some(4)).unwrap();
        snapshot(&mut run, 0);
        snapshot(&mut run, 1);
    }
    let packed = read_snapshot(comm, &packed_path, Some(1), |_| true).unwrap();
    let plain = read_snapshot(comm, &run_path, Some(1), |_| true).unwrap();
    assert_eq!(packed, plain);
    assert_eq!(
        read_series(comm, &packed_path, "totals").unwrap().rows,
        series.rows[..2]
    );
}

/// Cargo runs these tests on parallel threads of one process. A child started by `mpirun`
/// while another test has an HDF5 file open inherits that file descriptor, and with it the
/// file's flock (HDF5 1.10 does not open with O_CLOEXEC): the test's next open of the file then
/// fails with "unable to lock file" (EAGAIN) while the child lives. So a test holds this lock
/// while it has HDF5 files open or starts children; HDF5 itself is also not thread-safe.
static HDF5: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn hdf5_lock() -> std::sync::MutexGuard<'static, ()> {
    HDF5.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn tiny_config() -> Config {
    Config::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/tiny.toml")).unwrap()
}

#[test]
#[ignore = "the MPI program that the other tests start under mpirun"]
fn mpi_child() {
    if !common::started_as_mpi_child() {
        return;
    }
    let dir = PathBuf::from(std::env::var("BLASTSPH_IO_DIR").expect("BLASTSPH_IO_DIR"));
    let comm = MpiComm::init().expect("MPI initialised twice");
    exercise(&comm, &dir);
    // `comm` drops last: every HDF5 handle above is closed before MPI finalizes.
}

fn run_under_mpirun(ranks: usize) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("blastsph-io-mpi-{}-{ranks}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    common::run(
        common::mpi_child(ranks)
            .args(["--quiet", "--color", "never"])
            .env("BLASTSPH_IO_DIR", &dir),
        &format!("mpirun -n {ranks}"),
        Duration::from_secs(120),
    );
    dir
}

#[test]
fn one_two_and_three_ranks_write_the_same_files() {
    let _hdf5 = hdf5_lock();
    let one = run_under_mpirun(1);
    let two = run_under_mpirun(2);
    let three = run_under_mpirun(3);
    // Row order follows the writer's strips; sorted by id the layouts are identical.
    let (a, _) = read_layout(&Serial, &one.join("layout.h5"), |_| true).unwrap();
    let ka = std::fs::read(one.join("layout.k")).unwrap();
    for other in [&two, &three] {
        let (b, _) = read_layout(&Serial, &other.join("layout.h5"), |_| true).unwrap();
        assert_eq!(sorted_by_id(&a), sorted_by_id(&b));
        let kb = std::fs::read(other.join("layout.k")).unwrap();
        assert!(ka == kb, "LS-DYNA export depends on the rank count");
    }
    assert_eq!(a.len(), GLOBAL as usize);
    // Serial readers see the MPI-written run file too.
    let last = read_snapshot(&Serial, &two.join("run.h5"), Some(1), |_| true).unwrap();
    assert_eq!(last.values::<u64>("id").unwrap().len(), GLOBAL as usize);
    // The XDMF index the 2-rank run rewrote lists every snapshot of run.h5, each with the
    // global particle count.
    let xdmf = std::fs::read_to_string(two.join("run.xdmf")).unwrap();
    let snapshots = snapshot_count(&Serial, &two.join("run.h5")).unwrap();
    assert_eq!(xdmf.matches("<Time Value=").count(), snapshots, "{xdmf}");
    let positions = format!("run.h5:/snapshots/{:06}/x", snapshots - 1);
    assert!(xdmf.contains(&positions), "{xdmf}");
    let elements = format!("NumberOfElements=\"{GLOBAL}\"");
    assert_eq!(xdmf.matches(&elements).count(), snapshots, "{xdmf}");
}

#[test]
fn serial_comm_runs_the_same_checks() {
    let dir = std::env::temp_dir().join(format!("blastsph-io-serial-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let _hdf5 = hdf5_lock();
    exercise(&Serial, &dir);
}

/// Throughput, not a check: `mpirun -n 2 <io_mpi test exe> --ignored --exact io_bench
/// --nocapture` with BLASTSPH_IO_DIR, BLASTSPH_IO_BENCH_N (particles, default 1e6) and
/// BLASTSPH_IO_BENCH_DEFLATE (the run file's deflate level, default 0 = off).
#[test]
#[ignore = "benchmark, run by hand under mpirun"]
fn io_bench() {
    let Some(dir) = std::env::var_os("BLASTSPH_IO_DIR").map(PathBuf::from) else {
        eprintln!("io_bench: set BLASTSPH_IO_DIR (and run it under mpirun) to benchmark");
        return;
    };
    let n: usize = std::env::var("BLASTSPH_IO_BENCH_N").map_or(1_000_000, |v| v.parse().unwrap());
    let comm = MpiComm::init().expect("MPI initialised twice");
    let (rank, size) = (comm.rank(), comm.size());
    let (lo, hi) = (n * rank / size, n * (rank + 1) / size);
    let mine = hi - lo;
    let f = |i: usize| i as f64 * 1e-6;
    let id: Vec<u64> = (lo as u64..hi as u64).collect();
    let x: Vec<[f64; 2]> = (lo..hi).map(|i| [f(i), -f(i)]).collect();
    // Field values with full mantissas (like a solver's), so that compression is not flattered.
    let field = |i: usize| 1e3 * (1.0 + 0.1 * (i as f64 * 0.7).sin());
    let s: Vec<[f64; 4]> = (lo..hi).map(|i| [field(i); 4]).collect();
    let scalar: Vec<f64> = (lo..hi).map(field).collect();
    let deflate: u8 = std::env::var("BLASTSPH_IO_BENCH_DEFLATE").map_or(0, |v| v.parse().unwrap());
    let ints = vec![rank as i32; mine];
    let layout = Layout {
        id: id.clone(),
        x: x.clone(),
        region: vec![0; mine],
        material: vec![0; mine],
        volume: scalar.clone(),
        mass: scalar.clone(),
        spacing: scalar.clone(),
        materials: vec!["granite".into()],
    };
    let timed = |what: &str, bytes: usize, job: &mut dyn FnMut()| {
        comm.barrier();
        let start = Instant::now();
        job();
        comm.barrier();
        let secs = start.elapsed().as_secs_f64();
        if rank == 0 {
            println!(
                "{what}: {n} particles, {size} ranks: {secs:.3} s, {:.0} MB/s",
                (n * bytes) as f64 / secs / 1e6
            );
        }
    };
    let layout_path = dir.join("bench_layout.h5");
    timed("write_layout", 70, &mut || {
        write_layout(&comm, &layout_path, &layout, &info(size)).unwrap()
    });
    let edge = (n / 2) as f64 * 1e-6;
    timed("read_layout (half the rows per rank)", 70, &mut || {
        read_layout(&comm, &layout_path, |p| (p[0] < edge) == (rank == 0)).unwrap();
    });
    // The solver's 13 columns, 132 bytes per particle.
    let columns = [
        Column::new("id", "1", &id),
        Column::new("x", "m", &x),
        Column::new("v", "m/s", &x),
        Column::new("rho", "kg/m^3", &scalar),
        Column::new("p", "Pa", &scalar),
        Column::new("s", "Pa", &s),
        Column::new("e", "J/kg", &scalar),
        Column::new("mass", "kg/m", &scalar),
        Column::new("c", "m/s", &scalar),
        Column::new("h", "m", &scalar),
        Column::new("material", "1", &ints),
        Column::new("flags", "1", &ints),
        Column::new("rank", "1", &ints),
    ];
    let run_path = dir.join("bench_run.h5");
    let mut run =
        RunFile::create_compressed(&comm, &run_path, &[], (deflate > 0).then_some(deflate))
            .unwrap();
    for index in 0..3 {
        timed("write_snapshot", 132, &mut || {
            run.write_snapshot(&comm, index, index as f64, index as u64, &columns)
                .unwrap()
        });
    }
    drop(run);
    if rank == 0 {
        let bytes = std::fs::metadata(&run_path).unwrap().len();
        println!("run file, 3 snapshots, deflate {deflate}: {bytes} bytes");
    }
    timed("read_snapshot (half the rows per rank)", 132, &mut || {
        read_snapshot(&comm, &run_path, None, |p| (p[0] < edge) == (rank == 0)).unwrap();
    });
}
