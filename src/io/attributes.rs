//! Attributes of HDF5 objects: set (replacing an existing one) and read, strings and numbers,
//! scalars and arrays. Setting is collective under MPI: the same value on every rank.

use crate::{Error, Result};
use hdf5::types::VarLenUnicode;
use hdf5::{H5Type, Location};

fn replace_attr(loc: &Location, name: &str) -> Result<()> {
    if loc.attr_names()?.iter().any(|n| n == name) {
        loc.delete_attr(name)?;
    }
    Ok(())
}

fn to_vlen(name: &str, value: &str) -> Result<VarLenUnicode> {
    value
        .parse::<VarLenUnicode>()
        .map_err(|e| Error::Schema(format!("attribute {name}: {e}")))
}

/// Set a string attribute (replacing an existing one). Collective: same value on all ranks.
pub fn set_str_attr(loc: &Location, name: &str, value: &str) -> Result<()> {
    replace_attr(loc, name)?;
    let v = to_vlen(name, value)?;
    loc.new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&v)?;
    Ok(())
}

/// Set a string-array attribute (replacing an existing one).
pub fn set_strs_attr(loc: &Location, name: &str, values: &[String]) -> Result<()> {
    replace_attr(loc, name)?;
    let vs = values
        .iter()
        .map(|v| to_vlen(name, v))
        .collect::<Result<Vec<_>>>()?;
    loc.new_attr::<VarLenUnicode>()
        .shape([vs.len()])
        .create(name)?
        .write_raw(&vs[..])?;
    Ok(())
}

/// Set a numeric scalar attribute (replacing an existing one).
pub fn set_num_attr<T: H5Type>(loc: &Location, name: &str, value: T) -> Result<()> {
    replace_attr(loc, name)?;
    loc.new_attr::<T>().create(name)?.write_scalar(&value)?;
    Ok(())
}

/// Set a numeric array attribute (replacing an existing one).
pub fn set_nums_attr<T: H5Type>(loc: &Location, name: &str, values: &[T]) -> Result<()> {
    replace_attr(loc, name)?;
    loc.new_attr::<T>()
        .shape([values.len()])
        .create(name)?
        .write_raw(values)?;
    Ok(())
}

fn missing(loc: &Location, name: &str, e: hdf5::Error) -> Error {
    Error::Schema(format!("attribute {name} of {}: {e}", loc.name()))
}

pub fn str_attr(loc: &Location, name: &str) -> Result<String> {
    let v: VarLenUnicode = loc
        .attr(name)
        .and_then(|a| a.read_scalar())
        .map_err(|e| missing(loc, name, e))?;
    Ok(v.as_str().to_string())
}

pub fn strs_attr(loc: &Location, name: &str) -> Result<Vec<String>> {
    let vs: Vec<VarLenUnicode> = loc
        .attr(name)
        .and_then(|a| a.read_raw())
        .map_err(|e| missing(loc, name, e))?;
    Ok(vs.iter().map(|v| v.as_str().to_string()).collect())
}

pub fn num_attr<T: H5Type>(loc: &Location, name: &str) -> Result<T> {
    loc.attr(name)
        .and_then(|a| a.read_scalar())
        .map_err(|e| missing(loc, name, e))
}

pub fn nums_attr<T: H5Type>(loc: &Location, name: &str) -> Result<Vec<T>> {
    loc.attr(name)
        .and_then(|a| a.read_raw())
        .map_err(|e| missing(loc, name, e))
}
