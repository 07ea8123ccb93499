//! Serial tests of `io::snapshot`.

use super::*;
use crate::parallel::Serial;

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("blastsph-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

struct State {
    id: Vec<u64>,
    x: Vec<[f64; 2]>,
    v: Vec<[f64; 2]>,
    stress: Vec<[f64; 4]>,
    rho: Vec<f64>,
    material: Vec<i32>,
}

fn state(n: usize, t: f64) -> State {
    State {
        id: (0..n as u64).rev().collect(),
        x: (0..n).map(|i| [i as f64 * 1e-3, t]).collect(),
        v: (0..n).map(|i| [t * i as f64, -1.0]).collect(),
        stress: (0..n).map(|i| [i as f64, 2.0, 3.0, t]).collect(),
        rho: (0..n).map(|i| 2700.0 + i as f64).collect(),
        material: (0..n).map(|i| (i % 3) as i32).collect(),
    }
}

fn columns(s: &State) -> Vec<Column<'_>> {
    vec![
        Column::new("id", "1", &s.id),
        Column::new("x", "m", &s.x),
        Column::new("v", "m/s", &s.v),
        Column::new("stress", "Pa", &s.stress),
        Column::new("rho", "kg/m^3", &s.rho),
        Column::new("material", "1", &s.material),
    ]
}

/// The totals series (time, mass, energy) from row `from` on.
fn write_totals(run: &mut RunFile, rows: &[Vec<f64>], from: usize) {
    let columns = [("time", "s"), ("mass", "kg/m"), ("energy", "J/m")];
    run.write_series(&Serial, "totals", &columns, rows, from)
        .unwrap();
}

#[test]
fn snapshots_series_and_restart_append() {
    let comm = Serial;
    let path = temp("run.h5");
    let s0 = state(6, 0.0);
    let s1 = state(6, 1e-5);
    {
        let mut run = RunFile::create(&comm, &path, &[("config", "[run]\n".to_string())]).unwrap();
        run.write_snapshot(&comm, 0, 0.0, 0, &columns(&s0)).unwrap();
        let rows = vec![vec![0.0, 1.0, 2.0], vec![1e-6, 1.0, 2.5]];
        write_totals(&mut run, &rows, 0);
        run.write_series(
            &comm,
            "gauges/shaped",
            &[("time", "s"), ("sxx", "Pa")],
            &[vec![0.0, 5.0]],
            0,
        )
        .unwrap();
        assert!(run.write_snapshot(&comm, 0, 0.0, 0, &columns(&s0)).is_err());
    }
    assert_eq!(snapshot_count(&comm, &path).unwrap(), 1);
    {
        let mut run = RunFile::open_append(&comm, &path).unwrap();
        assert_eq!(run.attr("config").unwrap(), "[run]\n");
        assert_eq!(run.snapshot_count(), 1);
        run.write_snapshot(&comm, 1, 1e-5, 7, &columns(&s1))
            .unwrap();
        let rows = vec![
            vec![0.0, 1.0, 2.0],
            vec![1e-6, 1.0, 2.5],
            vec![2e-6, 1.0, 2.4],
        ];
        write_totals(&mut run, &rows, 2);
    }
    // A crash in the middle of snapshot 2: its group carries the `writing` mark.
    {
        let file = H5File::open_rw(&comm, &path).unwrap();
        let g = h5::ensure_group(file.root(), &xdmf::snapshot_group(2)).unwrap();
        h5::set_num_attr(&g, WRITING, 1u8).unwrap();
        h5::write_distributed(&comm, &file, &g, "x", &[0.5, 0.5], 2).unwrap();
    }
    assert_eq!(snapshot_count(&comm, &path).unwrap(), 2);
    let last = read_snapshot(&comm, &path, None, |_| true).unwrap();
    assert_eq!((last.index, last.time, last.step), (1, 1e-5, 7));
    assert_eq!(last.values::<u64>("id").unwrap(), &s1.id[..]);
    assert_eq!(last.values::<[f64; 2]>("x").unwrap(), &s1.x[..]);
    assert_eq!(last.values::<[f64; 2]>("v").unwrap(), &s1.v[..]);
    assert_eq!(last.values::<[f64; 4]>("stress").unwrap(), &s1.stress[..]);
    assert_eq!(last.values::<f64>("rho").unwrap(), &s1.rho[..]);
    assert_eq!(last.values::<i32>("material").unwrap(), &s1.material[..]);
    assert_eq!(last.column("stress").unwrap().unit, "Pa");
    assert!(last.values::<f64>("v").is_err());

    let first = read_snapshot(&comm, &path, Some(0), |p| p[0] > 2.5e-3).unwrap();
    assert_eq!(first.values::<u64>("id").unwrap(), &s0.id[3..]);
    assert_eq!(first.values::<f64>("rho").unwrap(), &s0.rho[3..]);
    assert!(read_snapshot(&comm, &path, Some(5), |_| true).is_err());

    let totals = read_series(&comm, &path, "totals").unwrap();
    assert_eq!(totals.columns, vec!["time", "mass", "energy"]);
    assert_eq!(totals.units, vec!["s", "kg/m", "J/m"]);
    assert_eq!(totals.rows.len(), 3);
    assert_eq!(totals.rows[2], vec![2e-6, 1.0, 2.4]);
    let gauge = read_series(&comm, &path, "gauges/shaped").unwrap();
    assert_eq!(gauge.rows, vec![vec![0.0, 5.0]]);

    let text = std::fs::read_to_string(xdmf::xdmf_path(&path)).unwrap();
    assert_eq!(text.matches("<Grid Name=\"snapshot").count(), 2);
    assert_xdmf_points_at_datasets(&text, &path);

    // The restarted run writes snapshot 2 again, replacing the half-written one.
    let mut run = RunFile::open_append(&comm, &path).unwrap();
    assert_eq!(run.snapshot_count(), 2);
    // A snapshot repeating the last one's step or time is refused.
    assert!(run
        .write_snapshot(&comm, 2, 1e-5, 9, &columns(&s0))
        .is_err());
    assert!(run
        .write_snapshot(&comm, 2, 2e-5, 7, &columns(&s0))
        .is_err());
    run.write_snapshot(&comm, 2, 2e-5, 9, &columns(&s0))
        .unwrap();
    drop(run);
    let replaced = read_snapshot(&comm, &path, None, |_| true).unwrap();
    assert_eq!((replaced.index, replaced.step), (2, 9));
    assert_eq!(replaced.values::<u64>("id").unwrap(), &s0.id[..]);
}

/// Every HDF data item of the XDMF names a dataset of the run file with its dimensions.
fn assert_xdmf_points_at_datasets(text: &str, path: &Path) {
    let file = H5File::open(&Serial, path).unwrap();
    let mut items = 0;
    for item in text.split("<DataItem ").skip(1) {
        let Some((head, rest)) = item.split_once('>') else {
            continue;
        };
        if !head.contains("Format=\"HDF\"") {
            continue;
        }
        let dims = head
            .split("Dimensions=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        let reference = rest.split('<').next().unwrap();
        let (name, dataset) = reference.split_once(':').unwrap();
        assert_eq!(name, "run.h5");
        let shape: Vec<String> = file
            .root()
            .dataset(dataset)
            .unwrap()
            .shape()
            .iter()
            .map(|d| d.to_string())
            .collect();
        assert_eq!(dims, shape.join(" "), "{dataset}");
        items += 1;
    }
    // Per snapshot: the connectivity, x; id, rho, material, v, stress.
    assert_eq!(items, 2 * (2 + 5));
}

#[test]
fn snapshot_without_positions_is_refused() {
    let comm = Serial;
    let path = temp("nox.h5");
    let mut run = RunFile::create(&comm, &path, &[]).unwrap();
    let rho = [1.0, 2.0];
    let cols = [Column::new("rho", "kg/m^3", &rho)];
    assert!(run.write_snapshot(&comm, 0, 0.0, 0, &cols).is_err());
}

#[test]
fn connectivity_is_written_once_and_completed_for_older_files() {
    let comm = Serial;
    let path = temp("poly.h5");
    let s0 = state(4, 0.0);
    {
        let mut run = RunFile::create(&comm, &path, &[]).unwrap();
        run.write_snapshot(&comm, 0, 0.0, 0, &columns(&s0)).unwrap();
        run.write_snapshot(&comm, 1, 1e-6, 3, &columns(&s0))
            .unwrap();
    }
    let read = |path: &Path| -> Vec<i64> {
        let file = H5File::open(&Serial, path).unwrap();
        let ds = file.root().dataset(&xdmf::polyvertex_dataset(4)).unwrap();
        h5::read_all(&file, &ds).unwrap()
    };
    assert_eq!(read(&path), vec![0, 1, 2, 3]);
    // A file without the connectivity: a restart writes it for its snapshots.
    {
        let file = H5File::open_rw(&Serial, &path).unwrap();
        file.root().unlink("polyvertex").unwrap();
    }
    let run = RunFile::open_append(&comm, &path).unwrap();
    run.complete_connectivity(&comm).unwrap();
    drop(run);
    assert_eq!(read(&path), vec![0, 1, 2, 3]);
    let text = std::fs::read_to_string(xdmf::xdmf_path(&path)).unwrap();
    assert_eq!(text.matches("poly.h5:/polyvertex/4<").count(), 2);
}

/// A file that is not a run file is refused with its path and what it lacks, as data.
#[test]
fn a_file_without_the_run_format_is_refused_as_such() {
    let path = temp("not_a_run.h5");
    hdf5::File::create(&path).unwrap();
    match snapshot_count(&Serial, &path) {
        Err(Error::WrongFormat {
            path: p,
            kind,
            expected,
            found,
        }) => {
            assert_eq!(
                (p, kind, expected, found),
                (path.clone(), "run", RUN_FORMAT, None)
            );
        }
        other => panic!("{other:?}"),
    }
    std::fs::remove_file(&path).ok();
}
