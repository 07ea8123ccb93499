"""One particle and its other-material neighbours over a run: its density ratio, pressure and
speed relative to them, their ρ/ρ0, p, crack flag, and the stress-pair acceleration they
exert (physics.rs `forces`: cubic spline, impedance-weighted cross pairs; no viscosity or
artificial stress): `python -m postprocess.neighbour_state OUT.h5 ID [--every N]`.
Reference densities are taken as each material's median density in the first snapshot."""

import argparse

import h5py
import numpy as np


def cubic_grad_over_r(r, h):
    """(dW/dr)/r of the 2-D cubic spline with support 2h."""
    s, q = 10 / (7 * np.pi * h * h), r / h
    if q < 1:
        return s / h * (-3 * q + 2.25 * q * q) / r
    return s / h * (-0.75 * (2 - q) ** 2) / r if q < 2 else 0.0


def stress(snap, j):
    s, p = snap["s"][j], snap["p"][j]
    return np.array([[s[0] - p, s[2]], [s[2], s[1] - p]])


def report(snap, pid, rho0, dx):
    x, mat, ids, rho = snap["x"], snap["material"], snap["id"], snap["rho"]
    i = int(np.where(ids == pid)[0][0])
    d_all = x[i] - x
    r_all = np.hypot(d_all[:, 0], d_all[:, 1])
    others = [j for j in np.where(r_all < 2 * snap["h"][i])[0] if mat[j] != mat[i]]
    acc, lines = np.zeros(2), []
    for j in others:
        d, r = d_all[j], r_all[j]
        zi, zj = rho[i] * snap["c"][i], rho[j] * snap["c"][j]
        wj = zj / (zi + zj)
        t = 2 * wj * stress(snap, i) + 2 * (1 - wj) * stress(snap, j)
        a = snap["mass"][j] / (rho[j] * rho[i]) * t @ (cubic_grad_over_r(r, snap["h"][i]) * d)
        acc += a
        if r < 1.5 * dx:
            dv = np.hypot(*(snap["v"][j] - snap["v"][i]))
            lines.append(
                f"    id {ids[j]} mat {mat[j]} r {r / dx:.2f} dx rho/rho0 {rho[j] / rho0[mat[j]]:.3f} "
                f"p {snap['p'][j] / 1e6:.1f} MPa crack {snap['crack'][j]:.0f} |dv| {dv:.0f} m/s "
                f"a towards it {-(a @ d) / r:.2e} m/s2"
            )
    print(
        f"{snap['time'] * 1e3:.3f} ms id {pid}: rho/rho0 {rho[i] / rho0[mat[i]]:.3f} "
        f"p {snap['p'][i] / 1e6:.1f} MPa, other-material pair acceleration "
        f"({acc[0]:.2e}, {acc[1]:.2e}) m/s2"
    )
    print("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(prog="python -m postprocess.neighbour_state", description=__doc__)
    ap.add_argument("run")
    ap.add_argument("id", type=int)
    ap.add_argument("--every", type=int, default=1, help="every N-th snapshot")
    ap.add_argument("--dx", type=float, default=2e-3, help="particle spacing in m")
    a = ap.parse_args()
    with h5py.File(a.run, "r") as f:
        keys = sorted(f["snapshots"].keys())
        first = f["snapshots"][keys[0]]
        mat0, rho_first = first["material"][:], first["rho"][:]
        rho0 = {m: float(np.median(rho_first[mat0 == m])) for m in np.unique(mat0)}
        names = ["x", "v", "material", "id", "rho", "p", "s", "c", "h", "mass", "crack"]
        for k in keys[:: a.every]:
            g = f["snapshots"][k]
            snap = {n: g[n][:] for n in names}
            snap["time"] = float(g.attrs["time"])
            report(snap, a.id, rho0, a.dx)


if __name__ == "__main__":
    main()
