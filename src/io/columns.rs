//! Particle columns as the run file's writer takes them and its readers return them: one
//! rank's rows of a named column with its unit, by element type.

use super::xdmf::ColumnKind;
use crate::Error;
use crate::Result;

/// One rank's rows of a particle column.
#[derive(Clone, Copy, Debug)]
pub enum ColumnData<'a> {
    F64(&'a [f64]),
    F64x2(&'a [[f64; 2]]),
    F64x4(&'a [[f64; 4]]),
    U64(&'a [u64]),
    I32(&'a [i32]),
}

impl ColumnData<'_> {
    pub fn len(&self) -> usize {
        match self {
            ColumnData::F64(d) => d.len(),
            ColumnData::F64x2(d) => d.len(),
            ColumnData::F64x4(d) => d.len(),
            ColumnData::U64(d) => d.len(),
            ColumnData::I32(d) => d.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn kind(&self) -> ColumnKind {
        match self {
            ColumnData::F64(_) => ColumnKind::F64,
            ColumnData::F64x2(_) => ColumnKind::F64x2,
            ColumnData::F64x4(_) => ColumnKind::F64x4,
            ColumnData::U64(_) => ColumnKind::U64,
            ColumnData::I32(_) => ColumnKind::I32,
        }
    }
}

/// A named particle column with its SI unit.
#[derive(Clone, Copy, Debug)]
pub struct Column<'a> {
    pub name: &'a str,
    pub unit: &'a str,
    pub data: ColumnData<'a>,
}

impl<'a> Column<'a> {
    /// The column `name` in `unit` holding `rows` (one element per particle).
    pub fn new<T: ColumnElement>(name: &'a str, unit: &'a str, rows: &'a [T]) -> Column<'a> {
        Column {
            name,
            unit,
            data: T::data(rows),
        }
    }
}

/// An element type a column can hold: ties the Rust type to its `ColumnData` and
/// `ColumnValues` variants, so writers and readers need no per-type code.
pub trait ColumnElement: Sized {
    /// The type's name in error messages.
    const KIND: &'static str;
    fn data(rows: &[Self]) -> ColumnData<'_>;
    fn rows(values: &ColumnValues) -> Option<&[Self]>;
}

macro_rules! column_element {
    ($($ty:ty => $variant:ident, $kind:literal;)*) => {$(
        impl ColumnElement for $ty {
            const KIND: &'static str = $kind;
            fn data(rows: &[Self]) -> ColumnData<'_> {
                ColumnData::$variant(rows)
            }
            fn rows(values: &ColumnValues) -> Option<&[Self]> {
                match values {
                    ColumnValues::$variant(d) => Some(d),
                    _ => None,
                }
            }
        }
    )*};
}

column_element! {
    f64 => F64, "f64";
    [f64; 2] => F64x2, "f64 x 2";
    [f64; 4] => F64x4, "f64 x 4";
    u64 => U64, "u64";
    i32 => I32, "i32";
}

/// Rows of a column read back.
#[derive(Clone, Debug, PartialEq)]
pub enum ColumnValues {
    F64(Vec<f64>),
    F64x2(Vec<[f64; 2]>),
    F64x4(Vec<[f64; 4]>),
    U64(Vec<u64>),
    I32(Vec<i32>),
}

impl ColumnValues {
    pub fn len(&self) -> usize {
        match self {
            ColumnValues::F64(d) => d.len(),
            ColumnValues::F64x2(d) => d.len(),
            ColumnValues::F64x4(d) => d.len(),
            ColumnValues::U64(d) => d.len(),
            ColumnValues::I32(d) => d.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Borrow as [`ColumnData`] (e.g. to write it again).
    pub fn as_data(&self) -> ColumnData<'_> {
        match self {
            ColumnValues::F64(d) => ColumnData::F64(d),
            ColumnValues::F64x2(d) => ColumnData::F64x2(d),
            ColumnValues::F64x4(d) => ColumnData::F64x4(d),
            ColumnValues::U64(d) => ColumnData::U64(d),
            ColumnValues::I32(d) => ColumnData::I32(d),
        }
    }
}

/// A snapshot column read back: name, unit, this rank's rows.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedColumn {
    pub name: String,
    pub unit: String,
    pub values: ColumnValues,
}

/// The rows of one snapshot this rank kept.
#[derive(Clone, Debug, PartialEq)]
pub struct SnapshotData {
    pub index: usize,
    pub time: f64,
    pub step: u64,
    pub columns: Vec<NamedColumn>,
}

fn wrong_kind(name: &str, want: &str) -> Error {
    Error::Schema(format!("snapshot column {name}: missing or not {want}"))
}

impl SnapshotData {
    pub fn column(&self, name: &str) -> Option<&NamedColumn> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// The rows of column `name`, which must hold elements of type `T`
    /// (e.g. `values::<[f64; 2]>("x")`).
    pub fn values<T: ColumnElement>(&self, name: &str) -> Result<&[T]> {
        self.column(name)
            .and_then(|c| T::rows(&c.values))
            .ok_or_else(|| wrong_kind(name, T::KIND))
    }
}

/// A time series read back.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub columns: Vec<String>,
    /// SI unit of each column (`1`: dimensionless).
    pub units: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}
