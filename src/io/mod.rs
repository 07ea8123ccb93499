//! Output and input files: parallel HDF5 (layouts, snapshots, time series), XDMF, LS-DYNA.
