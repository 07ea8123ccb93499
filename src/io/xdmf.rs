//! An XDMF index beside a run file so that ParaView opens its snapshots as a time series of
//! point clouds, with both of its XDMF readers (Xdmf3, the default, and the legacy "XDMF
//! Reader"): a temporal collection of polyvertex grids with the particle columns as
//! attributes, pointing into the HDF5 file by relative name.
//!
//! What both readers accept, checked with ParaView 5.11: an explicit polyvertex connectivity
//! (without one Xdmf3 makes no cells, so the default Surface view is blank), scalar columns
//! as `Scalar`, and N × 2 / N × 4 columns as `Matrix` attributes (2 and 4 components); Xdmf3
//! drops hyperslab data items and the legacy reader pads a 2-component `Vector` to 3.
//! The XML is written by quick-xml, which escapes names and file names.

use crate::{Error, Result};
use quick_xml::events::{BytesDecl, BytesText, Event};
use quick_xml::Writer;
use std::io;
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
    fn number_type(self) -> (&'static str, &'static str) {
        match self {
            ColumnKind::F64 | ColumnKind::F64x2 | ColumnKind::F64x4 => ("Float", "8"),
            ColumnKind::U64 => ("UInt", "8"),
            ColumnKind::I32 => ("Int", "4"),
        }
    }

    /// XDMF AttributeType: one value per row is a `Scalar`, several a `Matrix` of that many
    /// components (vectors x, y; tensors xx, yy, xy, zz).
    fn attribute_type(self) -> &'static str {
        if self.width() == 1 {
            "Scalar"
        } else {
            "Matrix"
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

/// The polyvertex connectivity 0, 1, …, rows − 1 (i64) that the grids of snapshots with
/// `rows` particles share.
pub fn polyvertex_dataset(rows: usize) -> String {
    format!("polyvertex/{rows}")
}

/// `run.h5` → `run.xdmf`.
pub fn xdmf_path(path_h5: &Path) -> PathBuf {
    path_h5.with_extension("xdmf")
}

type Xml = Writer<Vec<u8>>;

/// A `DataItem` reading `dataset` (absolute path in the HDF5 file named `h5_name`).
fn data_item(
    w: &mut Xml,
    h5_name: &str,
    dataset: &str,
    rows: usize,
    width: usize,
    (number, precision): (&str, &str),
) -> io::Result<()> {
    let dims = if width == 1 {
        rows.to_string()
    } else {
        format!("{rows} {width}")
    };
    w.create_element("DataItem")
        .with_attributes([
            ("Dimensions", dims.as_str()),
            ("NumberType", number),
            ("Precision", precision),
            ("Format", "HDF"),
        ])
        .write_text_content(BytesText::new(&format!("{h5_name}:/{dataset}")))?;
    Ok(())
}

fn grid(w: &mut Xml, h5_name: &str, snap: &SnapshotMeta) -> io::Result<()> {
    let group = snapshot_group(snap.index);
    let rows = snap.rows.to_string();
    w.create_element("Grid")
        .with_attributes([
            ("Name", format!("snapshot {:06}", snap.index).as_str()),
            ("GridType", "Uniform"),
        ])
        .write_inner_content(|w| {
            w.create_element("Time")
                .with_attribute(("Value", format!("{:e}", snap.time).as_str()))
                .write_empty()?;
            w.create_element("Topology")
                .with_attributes([
                    ("TopologyType", "Polyvertex"),
                    ("NumberOfElements", rows.as_str()),
                    ("NodesPerElement", "1"),
                ])
                .write_inner_content(|w| {
                    let connectivity = polyvertex_dataset(snap.rows);
                    data_item(w, h5_name, &connectivity, snap.rows, 1, ("Int", "8"))
                })?;
            w.create_element("Geometry")
                .with_attribute(("GeometryType", "XY"))
                .write_inner_content(|w| {
                    let x = format!("{group}/x");
                    data_item(w, h5_name, &x, snap.rows, 2, ("Float", "8"))
                })?;
            for (name, kind) in snap.columns.iter().filter(|(n, _)| n != "x") {
                w.create_element("Attribute")
                    .with_attributes([
                        ("Name", name.as_str()),
                        ("AttributeType", kind.attribute_type()),
                        ("Center", "Node"),
                    ])
                    .write_inner_content(|w| {
                        let ds = format!("{group}/{name}");
                        data_item(w, h5_name, &ds, snap.rows, kind.width(), kind.number_type())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

/// The XDMF text for `snapshots` of the run file named `h5_name` (relative to the XDMF).
pub fn xdmf_text(h5_name: &str, snapshots: &[SnapshotMeta]) -> Result<String> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    let written: io::Result<()> = (|| {
        w.write_event(Event::Decl(BytesDecl::new("1.0", None, None)))?;
        w.create_element("Xdmf")
            .with_attribute(("Version", "3.0"))
            .write_inner_content(|w| {
                w.create_element("Domain").write_inner_content(|w| {
                    w.create_element("Grid")
                        .with_attributes([
                            ("Name", "particles"),
                            ("GridType", "Collection"),
                            ("CollectionType", "Temporal"),
                        ])
                        .write_inner_content(|w| {
                            snapshots.iter().try_for_each(|snap| grid(w, h5_name, snap))
                        })?;
                    Ok(())
                })?;
                Ok(())
            })?;
        Ok(())
    })();
    written.map_err(|e| Error::Schema(format!("XDMF text: {e}")))?;
    let mut text =
        String::from_utf8(w.into_inner()).map_err(|e| Error::Schema(format!("XDMF text: {e}")))?;
    text.push('\n');
    Ok(text)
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
    std::fs::write(&tmp, xdmf_text(&h5_name, snapshots)?)?;
    std::fs::rename(&tmp, &target)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snaps() -> Vec<SnapshotMeta> {
        (0..3)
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
            .collect()
    }

    #[test]
    fn lists_every_snapshot_with_its_columns() {
        let text = xdmf_text("run.h5", &snaps()).unwrap();
        assert_eq!(text.matches("<Grid Name=\"snapshot").count(), 3);
        // id, v, stress, rho: one attribute per column, x is the geometry.
        assert_eq!(text.matches("<Attribute ").count(), 3 * 4);
        assert!(text.contains("Name=\"stress\" AttributeType=\"Matrix\""));
        assert!(text.contains("Name=\"v\" AttributeType=\"Matrix\""));
        assert!(text.contains("Name=\"rho\" AttributeType=\"Scalar\""));
        assert!(text.contains("run.h5:/snapshots/000002/stress"));
        assert!(text.contains("Dimensions=\"7 4\""));
        assert!(!text.contains("HyperSlab"));
        // Every grid has its explicit connectivity.
        assert_eq!(text.matches("TopologyType=\"Polyvertex\"").count(), 3);
        assert!(text.contains("run.h5:/polyvertex/7</DataItem>"));
        assert!(text.contains("<Time Value=\"2e-5\"/>"));
        assert_eq!(
            text.matches("<Grid").count(),
            text.matches("</Grid>").count()
        );
    }

    #[test]
    fn file_names_are_escaped() {
        let text = xdmf_text("r&d <1>.h5", &snaps()).unwrap();
        assert!(
            text.contains("r&amp;d &lt;1&gt;.h5:/snapshots/000000/x"),
            "{text}"
        );
        assert!(!text.contains("r&d"));
    }
}
