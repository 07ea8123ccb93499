//! One HDF5 file shared by all ranks, and the collective row I/O that layouts and snapshots
//! are built from.
//!
//! Under MPI the file is opened with the MPI-IO driver (also with a single rank under
//! `mpirun`), so every call that creates, opens or resizes objects or writes attributes is
//! collective: all ranks must make it in the same order with the same arguments. Row
//! transfers are collective too (`H5FD_MPIO_COLLECTIVE`): each rank passes its own rows and a
//! rank with none still takes part with an empty selection.
//!
//! Lifetime: every HDF5 handle (`H5File`, and any `Group`/`Dataset`/`Attribute` taken from
//! it) must be dropped before the `MpiComm` is, because dropping `MpiComm` finalizes MPI and
//! the MPI-IO driver closes its file through MPI.

use crate::parallel::Comm;
use crate::{Error, Result};
use hdf5::{Dataset, Group, H5Type};
use hdf5_sys::h5::{herr_t, hsize_t};
use hdf5_sys::h5i::hid_t;
use hdf5_sys::h5p::{H5FD_mpio_xfer_t, H5Pclose, H5Pcreate, H5Pset_dxpl_mpio};
use hdf5_sys::h5s::{
    H5S_seloper_t, H5Sclose, H5Screate_simple, H5Sselect_hyperslab, H5Sselect_none,
};
use std::path::Path;

pub use super::attributes::{
    num_attr, nums_attr, set_num_attr, set_nums_attr, set_str_attr, set_strs_attr, str_attr,
    strs_attr,
};
pub use super::table::{append_table, write_table};

/// An HDF5 file open on every rank of `comm` (parallel) or on this process only (serial).
///
/// Must be dropped before MPI finalizes (see the module docs).
pub struct H5File {
    file: hdf5::File,
    parallel: bool,
    /// Deflate level (with byte shuffling) for the datasets created through this handle.
    deflate: Option<u8>,
}

/// Rows per chunk of a table (time series): 64 KiB for 8 columns. A table's extent grows
/// with its rows, so a file holds at most one partly filled chunk per table.
pub const TABLE_CHUNK_ROWS: usize = 1024;

/// Rows per chunk of a compressed particle column (8 MiB for N × 4 f64 at most); an
/// uncompressed column is contiguous, exactly its rows.
pub const COLUMN_CHUNK_ROWS: usize = 1 << 18;

/// How a file is opened.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    Create,
    ReadOnly,
    ReadWrite,
}

impl H5File {
    /// Create (truncate) `path` on all ranks.
    pub fn create(comm: &dyn Comm, path: &Path) -> Result<H5File> {
        H5File::open_mode(comm, path, Mode::Create)
    }

    /// Open an existing file read-only on all ranks.
    pub fn open(comm: &dyn Comm, path: &Path) -> Result<H5File> {
        H5File::open_mode(comm, path, Mode::ReadOnly)
    }

    /// Open an existing file for appending on all ranks.
    pub fn open_rw(comm: &dyn Comm, path: &Path) -> Result<H5File> {
        H5File::open_mode(comm, path, Mode::ReadWrite)
    }

    fn open_mode(comm: &dyn Comm, path: &Path, mode: Mode) -> Result<H5File> {
        let mut builder = hdf5::File::with_options();
        let parallel = if let Some(raw) = comm.mpi_raw() {
            builder.with_fapl(|p| p.mpio(raw, None));
            true
        } else {
            false
        };
        let opened = match mode {
            Mode::Create => builder.create(path),
            Mode::ReadOnly => builder.open(path),
            Mode::ReadWrite => builder.open_rw(path),
        };
        let file = opened.map_err(|source| Error::Hdf5Open {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(H5File {
            file,
            parallel,
            deflate: None,
        })
    }

    /// Compress the datasets created from now on with deflate at `level` (1–9, after byte
    /// shuffling); `None` stores them uncompressed. The same on every rank.
    pub fn set_deflate(&mut self, level: Option<u8>) {
        self.deflate = level;
    }

    /// The deflate level of the datasets created through this handle.
    pub fn deflate(&self) -> Option<u8> {
        self.deflate
    }

    /// The root group.
    pub fn root(&self) -> &Group {
        &self.file
    }

    /// True when opened with the MPI-IO driver.
    pub fn is_parallel(&self) -> bool {
        self.parallel
    }

    /// Push buffered data to disk (collective under MPI).
    pub fn flush(&self) -> Result<()> {
        Ok(self.file.flush()?)
    }
}

/// A raw HDF5 id that is closed on drop.
struct Hid {
    id: hid_t,
    close: unsafe extern "C" fn(hid_t) -> herr_t,
}

impl Hid {
    fn new(id: hid_t, close: unsafe extern "C" fn(hid_t) -> herr_t, what: &str) -> Result<Hid> {
        if id < 0 {
            return Err(Error::Hdf5Call(format!("creating {what}")));
        }
        Ok(Hid { id, close })
    }
}

impl Drop for Hid {
    fn drop(&mut self) {
        // SAFETY: `id` was returned by the matching create call and is closed once.
        hdf5::sync::sync(|| unsafe {
            (self.close)(self.id);
        });
    }
}

pub(super) fn check(status: herr_t, what: &str) -> Result<()> {
    if status < 0 {
        Err(Error::Hdf5Call(what.to_string()))
    } else {
        Ok(())
    }
}

/// A dataset transfer property list: collective under MPI, default otherwise.
fn transfer_plist(parallel: bool) -> Result<Hid> {
    // SAFETY: H5open initialises the library globals read below; the ids are checked.
    unsafe {
        check(hdf5_sys::h5::H5open(), "H5open")?;
        let plist = Hid::new(
            H5Pcreate(*hdf5_sys::h5p::H5P_CLS_DATASET_XFER),
            H5Pclose,
            "transfer plist",
        )?;
        if parallel {
            check(
                H5Pset_dxpl_mpio(plist.id, H5FD_mpio_xfer_t::H5FD_MPIO_COLLECTIVE),
                "H5Pset_dxpl_mpio",
            )?;
        }
        Ok(plist)
    }
}

/// File and memory dataspaces selecting rows `start..start+count` of a dataset with
/// `dims` (first dimension = rows); an empty row range selects nothing.
fn row_spaces(dims: &[hsize_t], start: usize, count: usize) -> Result<(Hid, Hid)> {
    let rank = dims.len() as i32;
    // SAFETY: pointers refer to live local arrays of length `rank`; ids are checked.
    unsafe {
        let fspace = Hid::new(
            H5Screate_simple(rank, dims.as_ptr(), std::ptr::null()),
            H5Sclose,
            "file dataspace",
        )?;
        let mut mdims = dims.to_vec();
        mdims[0] = count as hsize_t;
        // A zero-sized memory space is not allowed everywhere; use one row and select none.
        let mut mdims_alloc = mdims.clone();
        mdims_alloc[0] = mdims_alloc[0].max(1);
        let mspace = Hid::new(
            H5Screate_simple(rank, mdims_alloc.as_ptr(), std::ptr::null()),
            H5Sclose,
            "memory dataspace",
        )?;
        if count == 0 {
            check(H5Sselect_none(fspace.id), "H5Sselect_none")?;
            check(H5Sselect_none(mspace.id), "H5Sselect_none")?;
        } else {
            let mut offset = vec![0 as hsize_t; dims.len()];
            offset[0] = start as hsize_t;
            check(
                H5Sselect_hyperslab(
                    fspace.id,
                    H5S_seloper_t::H5S_SELECT_SET,
                    offset.as_ptr(),
                    std::ptr::null(),
                    mdims.as_ptr(),
                    std::ptr::null(),
                ),
                "H5Sselect_hyperslab",
            )?;
        }
        Ok((fspace, mspace))
    }
}

fn dims_of(ds: &Dataset) -> Vec<hsize_t> {
    ds.shape().iter().map(|&d| d as hsize_t).collect()
}

fn row_width(dims: &[hsize_t]) -> usize {
    dims[1..].iter().product::<hsize_t>() as usize
}

/// Collectively write `data` (this rank's rows, flattened) to rows starting at `start`.
pub fn write_rows_at<T: H5Type>(
    file: &H5File,
    ds: &Dataset,
    start: usize,
    data: &[T],
) -> Result<()> {
    // Raw HDF5 calls take the crate's library lock like its own calls do.
    hdf5::sync::sync(|| write_rows_locked(file, ds, start, data))
}

fn write_rows_locked<T: H5Type>(
    file: &H5File,
    ds: &Dataset,
    start: usize,
    data: &[T],
) -> Result<()> {
    let dims = dims_of(ds);
    let width = row_width(&dims);
    let count = data.len() / width.max(1);
    debug_assert_eq!(count * width, data.len());
    let (fspace, mspace) = row_spaces(&dims, start, count)?;
    let plist = transfer_plist(file.parallel)?;
    let mem_type = hdf5::Datatype::from_type::<T>()?;
    // A rank without rows still calls H5Dwrite (collective) with an empty selection.
    let dummy: Vec<T> = Vec::new();
    let buf = if data.is_empty() {
        dummy.as_ptr()
    } else {
        data.as_ptr()
    };
    // SAFETY: the memory space has exactly `data.len()` elements selected (or none).
    unsafe {
        check(
            hdf5_sys::h5d::H5Dwrite(
                ds.id(),
                mem_type.id(),
                mspace.id,
                fspace.id,
                plist.id,
                buf.cast(),
            ),
            "H5Dwrite",
        )
    }
}

/// Collectively read rows `start..start + count` of `ds` (flattened, row-major).
pub fn read_rows<T: H5Type + Copy>(
    file: &H5File,
    ds: &Dataset,
    start: usize,
    count: usize,
) -> Result<Vec<T>> {
    hdf5::sync::sync(|| read_rows_locked(ds, start, count, file.parallel))
}

fn read_rows_locked<T: H5Type + Copy>(
    ds: &Dataset,
    start: usize,
    count: usize,
    collective: bool,
) -> Result<Vec<T>> {
    let dims = dims_of(ds);
    let width = row_width(&dims);
    let (fspace, mspace) = row_spaces(&dims, start, count)?;
    let plist = transfer_plist(collective)?;
    let mem_type = hdf5::Datatype::from_type::<T>()?;
    let mut out: Vec<T> = Vec::with_capacity((count * width).max(width));
    // SAFETY: the buffer has capacity for the selected elements; length set after the read.
    unsafe {
        check(
            hdf5_sys::h5d::H5Dread(
                ds.id(),
                mem_type.id(),
                mspace.id,
                fspace.id,
                plist.id,
                out.as_mut_ptr().cast(),
            ),
            "H5Dread",
        )?;
        out.set_len(count * width);
    }
    Ok(out)
}

/// Collectively read every row of `ds` on every rank.
pub fn read_all<T: H5Type + Copy>(file: &H5File, ds: &Dataset) -> Result<Vec<T>> {
    let rows = ds.shape().first().copied().unwrap_or(0);
    read_rows(file, ds, 0, rows)
}

/// The rows of a dataset that one rank keeps: a contiguous window `start..start+keep.len()`
/// (read in one collective transfer) and which rows of the window to keep.
#[derive(Clone, Debug, PartialEq)]
pub struct RowSubset {
    pub start: usize,
    pub keep: Vec<bool>,
}

impl RowSubset {
    /// The subset `mask` (one flag per dataset row) selects, trimmed to its first..last row.
    pub fn from_mask(mask: &[bool]) -> RowSubset {
        match (mask.iter().position(|&k| k), mask.iter().rposition(|&k| k)) {
            (Some(first), Some(last)) => RowSubset {
                start: first,
                keep: mask[first..=last].to_vec(),
            },
            _ => RowSubset {
                start: 0,
                keep: Vec::new(),
            },
        }
    }

    /// Number of rows kept.
    pub fn len(&self) -> usize {
        self.keep.iter().filter(|&&k| k).count()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Read the kept rows of `ds` (flattened, in file order). Every rank calls it, but each
    /// reads its window independently: the windows of different ranks overlap when a file
    /// written on some number of ranks is read on another, and Open MPI 4.1's default MPI-IO
    /// (OMPIO, fcoll vulcan) returns a collective read of such windows with the last rows of
    /// a window left unfilled (a 2-rank run file restarted on 3 ranks gave rank 1 garbage).
    pub fn read<T: H5Type + Copy>(&self, ds: &Dataset) -> Result<Vec<T>> {
        let width = row_width(&dims_of(ds));
        let window: Vec<T> =
            hdf5::sync::sync(|| read_rows_locked(ds, self.start, self.keep.len(), false))?;
        Ok(window
            .chunks_exact(width.max(1))
            .zip(&self.keep)
            .filter(|(_, &k)| k)
            .flat_map(|(row, _)| row.iter().copied())
            .collect())
    }
}

/// Collectively create dataset `name` in `group` holding every rank's rows in rank order
/// (`width` values per row: 1 gives a 1-D dataset, otherwise N × width) and write this
/// rank's `data` at its offset.
pub fn write_distributed<T: H5Type>(
    comm: &dyn Comm,
    file: &H5File,
    group: &Group,
    name: &str,
    data: &[T],
    width: usize,
) -> Result<Dataset> {
    let rows = data.len() / width;
    let (total, offset) = comm.offsets(rows);
    let mut builder = group.new_dataset::<T>();
    let chunk = total.min(COLUMN_CHUNK_ROWS);
    // An empty dataset stays contiguous (chunks cannot be empty).
    let deflate = file.deflate.filter(|_| chunk > 0);
    let ds = if width == 1 {
        if let Some(level) = deflate {
            builder = builder.chunk([chunk]).shuffle().deflate(level);
        }
        builder.shape([total]).create(name)?
    } else {
        if let Some(level) = deflate {
            builder = builder.chunk([chunk, width]).shuffle().deflate(level);
        }
        builder.shape([total, width]).create(name)?
    };
    write_rows_at(file, &ds, offset, data)?;
    Ok(ds)
}

/// Open group `path` (slash-separated), creating missing levels.
pub fn ensure_group(root: &Group, path: &str) -> Result<Group> {
    let mut group = root.clone();
    for part in path.split('/').filter(|p| !p.is_empty()) {
        group = if group.link_exists(part) {
            group.group(part)?
        } else {
            group.create_group(part)?
        };
    }
    Ok(group)
}

/// Flatten fixed-size rows (e.g. `[f64; 2]` points) into their scalars.
pub fn flatten<const W: usize, T: Copy>(rows: &[[T; W]]) -> Vec<T> {
    rows.iter().flat_map(|r| r.iter().copied()).collect()
}

/// Group a flat slice into fixed-size rows.
pub fn unflatten<const W: usize, T: Copy + Default>(flat: &[T]) -> Vec<[T; W]> {
    flat.chunks_exact(W)
        .map(|c| {
            let mut row = [T::default(); W];
            row.copy_from_slice(c);
            row
        })
        .collect()
}

#[cfg(test)]
#[path = "h5_tests.rs"]
mod tests;
