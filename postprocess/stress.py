"""Equivalent (von Mises) stress in plane strain from the deviatoric stress (xx, yy, xy, zz)."""

import numpy as np


def von_mises(s):
    """sqrt(½[(σxx−σyy)² + (σyy−σzz)² + (σzz−σxx)²] + 3σxy²) for rows of s = (xx, yy, xy, zz).

    Differences of the normal components do not depend on the pressure, so the deviatoric
    stress suffices; s_zz carries the plane-strain out-of-plane stress."""
    s = np.asarray(s, dtype=float)
    xx, yy, xy, zz = s[:, 0], s[:, 1], s[:, 2], s[:, 3]
    return np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2) + 3.0 * xy ** 2)
