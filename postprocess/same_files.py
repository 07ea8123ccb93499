"""``python -m postprocess.same_files A.h5 B.h5``: whether two HDF5 files hold the same data,
bit for bit: the same groups and datasets, each of the same shape and type with the same bytes
(NaNs alike when their bits are). Attributes are compared too; those named with ``--ignore-attr``
(e.g. a library version string) are left out. Prints every difference and exits 1 if there is
one (2 if a file is missing), else prints how many datasets and values were compared and exits 0.

``./run test-mpich`` checks with it that configs/tiny.toml on 2 ranks gives the same run file
under OpenMPI and under MPICH.
"""

from __future__ import annotations

import argparse
import os
import sys

import h5py
import numpy as np


def _walk(f):
    """{path: object} of every group and dataset below the root (root included, as "/")."""
    items = {"/": f}
    f.visititems(lambda name, obj: items.__setitem__("/" + name, obj))
    return items


def _same_values(a, b):
    """Whether two arrays (or scalars) read from HDF5 are the same bit for bit."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind == "O":  # variable-length strings or bytes
        return a.tolist() == b.tolist()
    return a.tobytes() == b.tobytes()


def differences(path_a, path_b, ignore_attrs=()):
    """(differences as lines, datasets compared, values compared) of two HDF5 files."""
    out = []
    datasets = values = 0
    with h5py.File(path_a, "r") as fa, h5py.File(path_b, "r") as fb:
        ia, ib = _walk(fa), _walk(fb)
        for name in sorted(set(ia) - set(ib)):
            out.append(f"{name}: only in {path_a}")
        for name in sorted(set(ib) - set(ia)):
            out.append(f"{name}: only in {path_b}")
        for name in sorted(set(ia) & set(ib)):
            a, b = ia[name], ib[name]
            if isinstance(a, h5py.Dataset) != isinstance(b, h5py.Dataset):
                out.append(f"{name}: a dataset in one file, a group in the other")
                continue
            if isinstance(a, h5py.Dataset):
                datasets += 1
                if a.shape != b.shape or a.dtype != b.dtype:
                    out.append(f"{name}: shape/type {a.shape} {a.dtype} vs {b.shape} {b.dtype}")
                else:
                    va, vb = a[()], b[()]
                    values += int(np.asarray(va).size)
                    if not _same_values(va, vb):
                        out.append(f"{name}: values differ{_first_difference(va, vb)}")
            for key in sorted(set(a.attrs) | set(b.attrs)):
                if key in ignore_attrs:
                    continue
                if key not in a.attrs or key not in b.attrs:
                    out.append(f"{name} @{key}: only in one file")
                elif not _same_values(a.attrs[key], b.attrs[key]):
                    out.append(f"{name} @{key}: {a.attrs[key]!r} vs {b.attrs[key]!r}")
    return out, datasets, values


def _first_difference(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind == "O" or a.ndim == 0:
        return ""
    flat_a = a.reshape(a.shape[0], -1) if a.ndim > 1 else a.reshape(-1, 1)
    flat_b = b.reshape(flat_a.shape)
    rows = [i for i in range(flat_a.shape[0]) if flat_a[i].tobytes() != flat_b[i].tobytes()]
    return f" in {len(rows)} of {flat_a.shape[0]} rows, first row {rows[0]}: {a[rows[0]]} vs {b[rows[0]]}"


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m postprocess.same_files", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--ignore-attr", action="append", default=[], metavar="NAME",
                    help="an attribute name left out of the comparison (repeatable)")
    args = ap.parse_args(argv)
    for path in (args.a, args.b):
        if not os.path.isfile(path):
            print(f"same_files: {path} does not exist", file=sys.stderr)
            return 2
    out, datasets, values = differences(args.a, args.b, set(args.ignore_attr))
    for line in out:
        print(line)
    if out:
        print(f"{len(out)} differences between {args.a} and {args.b}")
        return 1
    print(f"same: {datasets} datasets, {values} values, and every attribute equal bit for bit")
    return 0


if __name__ == "__main__":
    sys.exit(main())
