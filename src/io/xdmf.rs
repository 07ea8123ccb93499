//! An XDMF index beside a run file so that ParaView (Xdmf3 reader) opens its snapshots as a
//! time series of point clouds: a temporal collection of polyvertex grids with the particle
//! columns as attributes, pointing into the HDF5 file by relative name.

use crate::Result;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// How a column is stored: element type and values per row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnKind {
    F64,
    F64x2,
    F64x4,
    U64,
    I32,
}

impl ColumnKind {
    /// Values per row.
    pub fn width(self) -> usize {
        match self {
            ColumnKind::F64 | ColumnKind::U64 | ColumnKind::I32 => 1,
            ColumnKind::F64x2 => 2,
            ColumnKind::F64x4 => 4,
        }
    }

    /// XDMF NumberType and Precision.
    fn number_type(self) -> (&'static str, usize) {
        match self {
            ColumnKind::F64 | ColumnKind::F64x2 | ColumnKind::F64x4 => ("Float", 8),
            ColumnKind::U64 => ("UInt", 8),
            ColumnKind::I32 => ("Int", 4),
        }
    }

    /// Names of the scalar components ParaView is shown: the column itself, or one per
    /// component (vectors x, y; tensors xx, yy, xy, zz), because ParaView misreads
    /// 2-component XDMF vectors as 3-component ones.
    fn component_suffixes(self) -> &'static [&'static str] {
        match self {
            ColumnKind::F64 | ColumnKind::U64 | ColumnKind::I32 => &[""],
            ColumnKind::F64x2 => &["_x", "_y"],
            ColumnKind::F64x4 => &["_xx", "_yy", "_xy", "_zz"],
        }
    }
}

/// What the XDMF index needs to know about one snapshot.
#[derive(Clone, Debug, PartialEq)]
pub struct SnapshotMeta {
    pub index: usize,
    pub time: f64,
    pub step: u64,
    /// Global particle count.
    pub rows: usize,
    /// Columns by name, in file order; `x` is the geometry.
    pub columns: Vec<(String, ColumnKind)>,
}

/// The snapshot group path inside a run file.
pub fn snapshot_group(index: usize) -> String {
    format!("snapshots/{index:06}")
}

/// `run.h5` → `run.xdmf`.
pub fn xdmf_path(path_h5: &Path) -> PathBuf {
    path_h5.with_extension("xdmf")
}

fn data_item(
    out: &mut String,
    h5_name: &str,
    group: &str,
    name: &str,
    rows: usize,
    kind: ColumnKind,
) {
    let (number, precision) = kind.number_type();
    let dims = if kind.width() == 1 {
        rows.to_string()
    } else {
        format!("{rows} {}", kind.width())
    };
    let _ = writeln!(
        out,
        "          <DataItem Dimensions=\"{dims}\" NumberType=\"{number}\" Precision=\"{precision}\" \
         Format=\"HDF\">{h5_name}:/{group}/{name}</DataItem>"
    );
}

/// The XDMF text for `snapshots` of the run file named `h5_name` (relative to the XDMF).
pub fn xdmf_text(h5_name: &str, snapshots: &[SnapshotMeta]) -> String {
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n");
    out.push_str(
        "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
    );
    for snap in snapshots {
        let group = snapshot_group(snap.index);
        let _ = writeln!(
            out,
            "      <Grid Name=\"snapshot {:06}\" GridType=\"Uniform\">\n        <Time Value=\"{:e}\"/>",
            snap.index, snap.time
        );
        let _ = writeln!(
            out,
            "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>",
            snap.rows
        );
        out.push_str("        <Geometry GeometryType=\"XY\">\n");
        data_item(&mut out, h5_name, &group, "x", snap.rows, ColumnKind::F64x2);
        out.push_str("        </Geometry>\n");
        for (name, kind) in snap.columns.iter().filter(|(n, _)| n != "x") {
            for (component, suffix) in kind.component_suffixes().iter().enumerate() {
                let _ = writeln!(
                    out,
                    "        <Attribute Name=\"{name}{suffix}\" AttributeType=\"Scalar\" Center=\"Node\">"
                );
                if kind.width() == 1 {
                    data_item(&mut out, h5_name, &group, name, snap.rows, *kind);
                } else {
                    // Column `component` of the N x width dataset: start, stride, count.
                    let _ = writeln!(
                        out,
                        "          <DataItem ItemType=\"HyperSlab\" Dimensions=\"{} 1\">\n            \
                         <DataItem Dimensions=\"3 2\" Format=\"XML\">0 {component} 1 1 {} 1</DataItem>",
                        snap.rows, snap.rows
                    );
                    data_item(&mut out, h5_name, &group, name, snap.rows, *kind);
                    out.push_str("          </DataItem>\n");
                }
                out.push_str("        </Attribute>\n");
            }
        }
        out.push_str("      </Grid>\n");
    }
    out.push_str("    </Grid>\n  </Domain>\n</Xdmf>\n");
    out
}

/// Write `run.xdmf` beside `path_h5` listing `snapshots` (call on one rank only).
pub fn write_xdmf(path_h5: &Path, snapshots: &[SnapshotMeta]) -> Result<()> {
    let h5_name = path_h5
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let target = xdmf_path(path_h5);
    // Write then rename, so a reader never sees half a file.
    let tmp = target.with_extension("xdmf.tmp");
    std::fs::write(&tmp, xdmf_text(&h5_name, snapshots))?;
    std::fs::rename(&tmp, &target)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_every_snapshot_with_its_columns() {
        let snaps: Vec<SnapshotMeta> = (0..3)
            .map(|i| SnapshotMeta {
                index: i,
                time: i as f64 * 1e-5,
                step: 10 * i as u64,
                rows: 5 + i,
                columns: vec![
                    ("id".into(), ColumnKind::U64),
                    ("x".into(), ColumnKind::F64x2),
                    ("v".into(), ColumnKind::F64x2),
                    ("stress".into(), ColumnKind::F64x4),
                    ("rho".into(), ColumnKind::F64),
                ],
            })
            .collect();
        let text = xdmf_text("run.h5", &snaps);
        assert_eq!(text.matches("<Grid Name=\"snapshot").count(), 3);
        // id, v_x, v_y, stress_xx, stress_yy, stress_xy, stress_zz, rho.
        assert_eq!(text.matches("<Attribute ").count(), 3 * 8);
        assert!(text.contains("Name=\"stress_xy\""));
        assert!(text.contains("run.h5:/snapshots/000002/stress"));
        assert!(text.contains("Dimensions=\"7 4\""));
        // stress_xy of snapshot 2 (7 rows) is column 2 of the 7 x 4 dataset.
        assert!(text.contains("<DataItem Dimensions=\"3 2\" Format=\"XML\">0 2 1 1 7 1</DataItem>"));
        assert!(text.contains("<Time Value=\"2e-5\"/>"));
        assert_eq!(
            text.matches("<Grid").count(),
            text.matches("</Grid>").count()
        );
    }
}
