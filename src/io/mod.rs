//! Output and input files: parallel HDF5 (layouts, snapshots, time series), XDMF, LS-DYNA.
//!
//! Every HDF5 handle (`H5File`, `RunFile`, groups and datasets taken from them) must be
//! dropped before the `MpiComm`, whose drop finalizes MPI. File layouts: docs/io.md.

pub mod h5;
pub mod layout;
pub mod lsdyna;
pub mod snapshot;
pub mod xdmf;

pub use layout::{read_layout, write_layout, LayoutInfo};
pub use lsdyna::write_keyword;
pub use snapshot::{
    read_series, read_snapshot, snapshot_count, Column, ColumnData, ColumnElement, ColumnValues,
    RunFile, Series, SnapshotData,
};
pub use xdmf::write_xdmf;
