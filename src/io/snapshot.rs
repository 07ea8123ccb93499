//! The solver's run file: snapshots of the particle state, time series (totals, gauges) and
//! the XDMF index beside it.
//!
//! Layout (see docs/io.md): root attributes `format` = "blastsph-run", `version` and whatever
//! the solver passes (config text, …); `snapshots/NNNNNN` groups with attributes `time` (s),
//! `step`, `particles`, holding one dataset per column (rows in rank order, attribute `unit`);
//! `series/NAME` 2-D datasets (rows × columns, attribute `columns`), rewritten at every call.
//!
//! All methods are collective. A `RunFile` must be dropped before MPI finalizes.

use super::h5::{self, H5File, RowSubset};
use super::xdmf::{self, ColumnKind, SnapshotMeta};
use crate::parallel::Comm;
use crate::{Error, Result};
use hdf5::types::{FloatSize, IntSize, TypeDescriptor};
use hdf5::Group;
use std::path::{Path, PathBuf};

pub use super::columns::{
    Column, ColumnData, ColumnElement, ColumnValues, NamedColumn, Series, SnapshotData,
};
pub use super::xdmf::write_xdmf;

pub const RUN_FORMAT: &str = "blastsph-run";

/// Attribute present on a snapshot group while it is being written; readers skip such a
/// group, so a crash during a snapshot loses only that snapshot.
const WRITING: &str = "writing";

/// The run file, open on every rank for writing. Drop before MPI finalizes.
pub struct RunFile {
    file: H5File,
    path: PathBuf,
    snapshots: Vec<SnapshotMeta>,
}

impl RunFile {
    /// Create (truncate) `path` with root attributes `attrs` (e.g. ("config", text)).
    pub fn create(comm: &dyn Comm, path: &Path, attrs: &[(&str, String)]) -> Result<RunFile> {
        RunFile::create_compressed(comm, path, attrs, None)
    }

    /// [`RunFile::create`] with its datasets compressed by deflate at `level` (1–9).
    pub fn create_compressed(
        comm: &dyn Comm,
        path: &Path,
        attrs: &[(&str, String)],
        level: Option<u8>,
    ) -> Result<RunFile> {
        let mut file = H5File::create(comm, path)?;
        file.set_deflate(level);
        let root = file.root();
        h5::set_str_attr(root, "format", RUN_FORMAT)?;
        h5::set_str_attr(root, "version", crate::VERSION)?;
        for (name, value) in attrs {
            h5::set_str_attr(root, name, value)?;
        }
        root.create_group("snapshots")?;
        root.create_group("series")?;
        let run = RunFile {
            file,
            path: path.to_path_buf(),
            snapshots: Vec::new(),
        };
        run.write_index(comm)?;
        Ok(run)
    }

    /// Open an existing run file to append snapshots (restart).
    pub fn open_append(comm: &dyn Comm, path: &Path) -> Result<RunFile> {
        RunFile::open_append_compressed(comm, path, None)
    }

    /// [`RunFile::open_append`], compressing the datasets it adds at deflate `level`.
    pub fn open_append_compressed(
        comm: &dyn Comm,
        path: &Path,
        level: Option<u8>,
    ) -> Result<RunFile> {
        let mut file = H5File::open_rw(comm, path)?;
        file.set_deflate(level);
        check_format(&file, path)?;
        let snapshots = snapshot_metas(&file)?;
        Ok(RunFile {
            file,
            path: path.to_path_buf(),
            snapshots,
        })
    }

    /// A string attribute of the root group.
    pub fn attr(&self, name: &str) -> Result<String> {
        h5::str_attr(self.file.root(), name)
    }

    /// Set a string attribute of the root group (same value on every rank).
    pub fn set_attr(&self, name: &str, value: &str) -> Result<()> {
        h5::set_str_attr(self.file.root(), name, value)
    }

    /// Number of snapshots in the file.
    pub fn snapshot_count(&self) -> usize {
        self.snapshots.len()
    }

    /// Write snapshot `index` at `time` (s) and `step`: every rank passes its owned rows of
    /// each column (the same columns in the same order on every rank; one must be `x`).
    /// Flushes the file and rewrites the XDMF index.
    pub fn write_snapshot(
        &mut self,
        comm: &dyn Comm,
        index: usize,
        time: f64,
        step: u64,
        columns: &[Column],
    ) -> Result<()> {
        let rows = columns.first().map_or(0, |c| c.data.len());
        crate::parallel::agree(comm, check_columns(columns, rows))?;
        if let Some(last) = self.snapshots.last().filter(|m| m.index < index) {
            if step <= last.step || time <= last.time {
                return Err(Error::Schema(format!(
                    "{}: snapshot {index} at step {step}, t = {time:e} s does not follow \
                     snapshot {} at step {}, t = {:e} s",
                    self.path.display(),
                    last.index,
                    last.step,
                    last.time
                )));
            }
        }
        let name = xdmf::snapshot_group(index);
        let root = self.file.root();
        if root.link_exists(&name) {
            if is_complete(&root.group(&name)?)? {
                return Err(Error::Schema(format!(
                    "{}: snapshot {index} exists already",
                    self.path.display()
                )));
            }
            // Left half-written by a crash: replace it.
            root.unlink(&name)?;
        }
        let group = h5::ensure_group(root, &name)?;
        // Marks the snapshot incomplete until every column is on disk.
        h5::set_num_attr(&group, WRITING, 1u8)?;
        let (total, _) = comm.offsets(rows);
        h5::set_num_attr(&group, "time", time)?;
        h5::set_num_attr(&group, "step", step)?;
        h5::set_num_attr(&group, "particles", total as u64)?;
        for column in columns {
            let ds = write_column(comm, &self.file, &group, column)?;
            h5::set_str_attr(&ds, "unit", column.unit)?;
        }
        self.write_connectivity(comm, rows, total)?;
        self.file.flush()?;
        group.delete_attr(WRITING)?;
        self.file.flush()?;
        self.snapshots.push(SnapshotMeta {
            index,
            time,
            step,
            rows: total,
            columns: columns
                .iter()
                .map(|c| (c.name.to_string(), c.data.kind()))
                .collect(),
        });
        self.write_index(comm)
    }

    /// Write the time series `name` (e.g. "totals", "gauges/shaped") of `columns` (name and
    /// SI unit each): `rows` is the whole history so far on rank 0 (other ranks may pass
    /// nothing), each row one value per column, of which the first `from` are in the file already. The dataset is resized to
    /// the rows and the rows after `from` appended, so a crash loses at most one interval.
    pub fn write_series(
        &mut self,
        comm: &dyn Comm,
        name: &str,
        columns: &[(&str, &str)],
        rows: &[Vec<f64>],
        from: usize,
    ) -> Result<()> {
        crate::parallel::agree(comm, check_units(name, columns))?;
        let group = self.series_group(name)?;
        let leaf = name.rsplit('/').next().unwrap_or(name);
        let ds = h5::write_table(comm, &self.file, &group, leaf, columns.len(), rows, from)?;
        self.finish_series(&ds, columns)
    }

    /// Set the time series `name` to its first `from` rows in the file followed by the rows
    /// of `new` (flattened, one value per column; rank 0's count, other ranks may pass
    /// nothing): what a writer that keeps only its unwritten rows calls.
    pub fn append_series(
        &mut self,
        comm: &dyn Comm,
        name: &str,
        columns: &[(&str, &str)],
        new: &[f64],
        from: usize,
    ) -> Result<()> {
        crate::parallel::agree(comm, check_units(name, columns))?;
        let group = self.series_group(name)?;
        let leaf = name.rsplit('/').next().unwrap_or(name);
        let ds = h5::append_table(comm, &self.file, &group, leaf, columns.len(), new, from)?;
        self.finish_series(&ds, columns)
    }

    fn series_group(&self, name: &str) -> Result<Group> {
        let parent = match name.rsplit_once('/') {
            Some((p, _)) => format!("series/{p}"),
            None => "series".to_string(),
        };
        h5::ensure_group(self.file.root(), &parent)
    }

    fn finish_series(&self, ds: &hdf5::Dataset, columns: &[(&str, &str)]) -> Result<()> {
        let names: Vec<String> = columns.iter().map(|c| c.0.to_string()).collect();
        let units: Vec<String> = columns.iter().map(|c| c.1.to_string()).collect();
        h5::set_strs_attr(ds, "columns", &names)?;
        h5::set_strs_attr(ds, "units", &units)?;
        self.file.flush()
    }

    /// The XDMF grids' polyvertex connectivity 0..total − 1 for `total` particles, written
    /// once per particle count (this rank's `rows` at its offset).
    fn write_connectivity(&self, comm: &dyn Comm, rows: usize, total: usize) -> Result<()> {
        let path = xdmf::polyvertex_dataset(total);
        let (parent, leaf) = path.rsplit_once('/').unwrap_or(("", &path));
        let group = h5::ensure_group(self.file.root(), parent)?;
        if group.link_exists(leaf) {
            return Ok(());
        }
        let (_, offset) = comm.offsets(rows);
        let vertices: Vec<i64> = (offset..offset + rows).map(|i| i as i64).collect();
        let ds = h5::write_distributed(comm, &self.file, &group, leaf, &vertices, 1)?;
        h5::set_str_attr(&ds, "unit", "1")
    }

    /// Write the XDMF connectivity of every particle count of the file's snapshots that has
    /// none yet (a restart calls it before appending).
    pub fn complete_connectivity(&self, comm: &dyn Comm) -> Result<()> {
        let (rank, size) = (comm.rank(), comm.size().max(1));
        let mut totals: Vec<usize> = self.snapshots.iter().map(|m| m.rows).collect();
        totals.dedup();
        for total in totals {
            let share = total / size + usize::from(rank < total % size);
            self.write_connectivity(comm, share, total)?;
        }
        Ok(())
    }

    fn write_index(&self, comm: &dyn Comm) -> Result<()> {
        let written = if comm.rank() == 0 {
            write_xdmf(&self.path, &self.snapshots)
        } else {
            Ok(())
        };
        crate::parallel::agree(comm, written)
    }
}

/// Every column of the series `name` has a unit (`1` when dimensionless).
fn check_units(name: &str, columns: &[(&str, &str)]) -> Result<()> {
    match columns.iter().find(|c| c.1.is_empty()) {
        Some((column, _)) => Err(Error::Schema(format!(
            "series {name}: column {column} has no unit (use \"1\" when dimensionless)"
        ))),
        None => Ok(()),
    }
}

/// Every column has `rows` rows and a unit, and one is the positions `x`.
fn check_columns(columns: &[Column], rows: usize) -> Result<()> {
    if let Some(bad) = columns.iter().find(|c| c.unit.is_empty()) {
        return Err(Error::Schema(format!(
            "snapshot column {} has no unit (use \"1\" when dimensionless)",
            bad.name
        )));
    }
    if let Some(bad) = columns.iter().find(|c| c.data.len() != rows) {
        return Err(Error::Schema(format!(
            "snapshot column {} has {} rows, {} has {rows}",
            bad.name,
            bad.data.len(),
            columns[0].name
        )));
    }
    if !columns
        .iter()
        .any(|c| c.name == "x" && c.data.kind() == ColumnKind::F64x2)
    {
        return Err(Error::Schema(
            "snapshot needs an x column of f64 x 2".into(),
        ));
    }
    Ok(())
}

fn write_column(
    comm: &dyn Comm,
    file: &H5File,
    group: &Group,
    column: &Column,
) -> Result<hdf5::Dataset> {
    let name = column.name;
    match column.data {
        ColumnData::F64(d) => h5::write_distributed(comm, file, group, name, d, 1),
        ColumnData::F64x2(d) => h5::write_distributed(comm, file, group, name, &h5::flatten(d), 2),
        ColumnData::F64x4(d) => h5::write_distributed(comm, file, group, name, &h5::flatten(d), 4),
        ColumnData::U64(d) => h5::write_distributed(comm, file, group, name, d, 1),
        ColumnData::I32(d) => h5::write_distributed(comm, file, group, name, d, 1),
    }
}

fn check_format(file: &H5File, path: &Path) -> Result<()> {
    let format = h5::str_attr(file.root(), "format").map_err(|_| Error::WrongFormat {
        path: path.to_path_buf(),
        kind: "run",
        expected: RUN_FORMAT,
        found: None,
    })?;
    if format != RUN_FORMAT {
        return Err(Error::WrongFormat {
            path: path.to_path_buf(),
            kind: "run",
            expected: RUN_FORMAT,
            found: Some(format),
        });
    }
    Ok(())
}

/// The kind of a stored column, from its element type and shape.
fn stored_kind(ds: &hdf5::Dataset) -> Result<ColumnKind> {
    let shape = ds.shape();
    let width = shape.get(1).copied().unwrap_or(1);
    let desc = ds.dtype()?.to_descriptor()?;
    let kind = match (desc, width) {
        (TypeDescriptor::Float(FloatSize::U8), 1) => ColumnKind::F64,
        (TypeDescriptor::Float(FloatSize::U8), 2) => ColumnKind::F64x2,
        (TypeDescriptor::Float(FloatSize::U8), 4) => ColumnKind::F64x4,
        (TypeDescriptor::Unsigned(IntSize::U8), 1) => ColumnKind::U64,
        (TypeDescriptor::Integer(IntSize::U4), 1) => ColumnKind::I32,
        (desc, w) => {
            return Err(Error::Schema(format!(
                "dataset {}: unsupported column type {desc:?} x {w}",
                ds.name()
            )))
        }
    };
    Ok(kind)
}

/// Snapshot indices of the complete snapshots in the file, ascending.
fn snapshot_indices(file: &H5File) -> Result<Vec<usize>> {
    let group = file.root().group("snapshots")?;
    let mut indices = Vec::new();
    for name in group.member_names()? {
        if let Ok(index) = name.parse::<usize>() {
            if is_complete(&group.group(&name)?)? {
                indices.push(index);
            }
        }
    }
    indices.sort_unstable();
    Ok(indices)
}

/// False for a snapshot whose writing was interrupted.
fn is_complete(group: &Group) -> Result<bool> {
    Ok(!group.attr_names()?.iter().any(|n| n == WRITING))
}

fn snapshot_metas(file: &H5File) -> Result<Vec<SnapshotMeta>> {
    let mut metas = Vec::new();
    for index in snapshot_indices(file)? {
        let group = file.root().group(&xdmf::snapshot_group(index))?;
        let mut columns = Vec::new();
        for ds in group.datasets()? {
            let name = ds.name().rsplit('/').next().unwrap_or_default().to_string();
            columns.push((name, stored_kind(&ds)?));
        }
        metas.push(SnapshotMeta {
            index,
            time: h5::num_attr(&group, "time")?,
            step: h5::num_attr(&group, "step")?,
            rows: h5::num_attr::<u64>(&group, "particles")? as usize,
            columns,
        });
    }
    Ok(metas)
}

/// Number of snapshots in the run file `path` (collective).
pub fn snapshot_count(comm: &dyn Comm, path: &Path) -> Result<usize> {
    let file = H5File::open(comm, path)?;
    check_format(&file, path)?;
    Ok(snapshot_indices(&file)?.len())
}

/// Collectively read snapshot `index` (None = the last one) of the run file `path`; each rank
/// keeps the rows whose position `x` its `keep` accepts, in file order.
pub fn read_snapshot(
    comm: &dyn Comm,
    path: &Path,
    index: Option<usize>,
    keep: impl Fn([f64; 2]) -> bool,
) -> Result<SnapshotData> {
    let file = H5File::open(comm, path)?;
    check_format(&file, path)?;
    let indices = snapshot_indices(&file)?;
    let index = match index {
        Some(i) if indices.contains(&i) => i,
        None if !indices.is_empty() => *indices.last().unwrap(),
        _ => {
            return Err(Error::Schema(format!(
                "{}: no snapshot {index:?} (has {} snapshots)",
                path.display(),
                indices.len()
            )))
        }
    };
    let group = file.root().group(&xdmf::snapshot_group(index))?;
    let x: Vec<[f64; 2]> = h5::unflatten(&h5::read_all::<f64>(&file, &group.dataset("x")?)?);
    let mask: Vec<bool> = x.iter().map(|&p| keep(p)).collect();
    let subset = RowSubset::from_mask(&mask);
    let mut columns = Vec::new();
    for ds in group.datasets()? {
        let name = ds.name().rsplit('/').next().unwrap_or_default().to_string();
        let values = match stored_kind(&ds)? {
            ColumnKind::F64 => ColumnValues::F64(subset.read(&ds)?),
            ColumnKind::F64x2 => ColumnValues::F64x2(h5::unflatten(&subset.read(&ds)?)),
            ColumnKind::F64x4 => ColumnValues::F64x4(h5::unflatten(&subset.read(&ds)?)),
            ColumnKind::U64 => ColumnValues::U64(subset.read(&ds)?),
            ColumnKind::I32 => ColumnValues::I32(subset.read(&ds)?),
        };
        let unit = h5::str_attr(&ds, "unit").unwrap_or_default();
        columns.push(NamedColumn { name, unit, values });
    }
    Ok(SnapshotData {
        index,
        time: h5::num_attr(&group, "time")?,
        step: h5::num_attr(&group, "step")?,
        columns,
    })
}

/// Collectively read the time series `name` of the run file `path` (every rank gets it all).
pub fn read_series(comm: &dyn Comm, path: &Path, name: &str) -> Result<Series> {
    let file = H5File::open(comm, path)?;
    check_format(&file, path)?;
    let ds = file.root().dataset(&format!("series/{name}"))?;
    let columns = h5::strs_attr(&ds, "columns")?;
    // A series without a `units` attribute gives none.
    let units = h5::strs_attr(&ds, "units").unwrap_or_default();
    let flat: Vec<f64> = h5::read_all(&file, &ds)?;
    let rows = flat
        .chunks_exact(columns.len().max(1))
        .map(|r| r.to_vec())
        .collect();
    Ok(Series {
        columns,
        units,
        rows,
    })
}

#[cfg(test)]
#[path = "snapshot_tests.rs"]
mod tests;
