//! Time-series tables: resizable 2-D datasets of f64 rows that rank 0 fills and every rank
//! resizes collectively (see [`super::h5`] for the collective rules).

use super::h5::{write_rows_at, H5File, TABLE_CHUNK_ROWS};
use crate::parallel::{agree, Comm};
use crate::{Error, Result};
use hdf5::{Dataset, Extent, Group, SimpleExtents};

/// Collectively create (or grow/shrink) a resizable 2-D dataset `name` of `ncols` columns
/// to hold the table `rows` (significant on rank 0 only; others may pass nothing), of which
/// the first `from` rows are in the dataset already: only the rows after them are written.
pub fn write_table(
    comm: &dyn Comm,
    file: &H5File,
    group: &Group,
    name: &str,
    ncols: usize,
    rows: &[Vec<f64>],
    from: usize,
) -> Result<Dataset> {
    // Check rank 0's rows before any collective call, and let every rank know the outcome.
    let flat = if comm.rank() == 0 {
        let bad = rows.iter().position(|row| row.len() != ncols);
        let checked = match bad {
            Some(i) => Err(Error::Schema(format!(
                "table {name}: row {i} has {} values, expected {ncols}",
                rows[i].len()
            ))),
            None if from > rows.len() => Err(Error::Schema(format!(
                "table {name}: {from} rows written, only {} given",
                rows.len()
            ))),
            None => Ok(rows[from..].concat()),
        };
        agree(comm, checked)?
    } else {
        agree(comm, Ok(()))?;
        Vec::new()
    };
    append_table(comm, file, group, name, ncols, &flat, from)
}

/// Collectively set the resizable 2-D dataset `name` of `ncols` columns (created if missing)
/// to `from` rows already in it followed by the rows of `new` (flattened, row-major): rank 0's
/// `from` and `new` count, the other ranks may pass nothing. The dataset is chunked by
/// [`TABLE_CHUNK_ROWS`] rows and its extent is exactly its rows. The caller keeps only the rows
/// not yet written, so a long run holds no table in memory.
pub fn append_table(
    comm: &dyn Comm,
    file: &H5File,
    group: &Group,
    name: &str,
    ncols: usize,
    new: &[f64],
    from: usize,
) -> Result<Dataset> {
    let ncols = ncols.max(1);
    let whole = if comm.rank() == 0 && !new.len().is_multiple_of(ncols) {
        Err(Error::Schema(format!(
            "table {name}: {} values are not whole rows of {ncols}",
            new.len()
        )))
    } else {
        Ok(())
    };
    agree(comm, whole)?;
    let from = broadcast_len(comm, from);
    let nrows = from + broadcast_len(comm, new.len() / ncols);
    let ds = if group.link_exists(name) {
        let ds = group.dataset(name)?;
        ds.resize([nrows, ncols])?;
        ds
    } else {
        let extents = SimpleExtents::from_vec(vec![Extent::resizable(nrows), Extent::fixed(ncols)]);
        let mut builder = group.new_dataset::<f64>().chunk([TABLE_CHUNK_ROWS, ncols]);
        if let Some(level) = file.deflate() {
            builder = builder.shuffle().deflate(level);
        }
        builder.shape(extents).create(name)?
    };
    let mine: &[f64] = if comm.rank() == 0 { new } else { &[] };
    write_rows_at(file, &ds, from, mine)?;
    Ok(ds)
}

/// Rank 0's `len`, known to every rank.
fn broadcast_len(comm: &dyn Comm, len: usize) -> usize {
    let mut bytes = if comm.rank() == 0 {
        (len as u64).to_le_bytes().to_vec()
    } else {
        Vec::new()
    };
    comm.broadcast_bytes(0, &mut bytes);
    let mut word = [0u8; 8];
    word.copy_from_slice(&bytes[..8]);
    u64::from_le_bytes(word) as usize
}
