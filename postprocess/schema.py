"""Names in the blastsph HDF5 run file, in one place.

The run file (written by src/io/snapshot.rs, columns chosen by the solver): root attributes
`format`, `version`, `config` (the TOML text of the run) and `materials` (names by material
index); groups `snapshots/NNNNNN` with attributes `time`, `step` and one dataset per column;
`series/<name>` 2-D datasets whose attribute `columns` names the columns.
"""

# Root attributes.
ATTR_FORMAT = "format"
ATTR_VERSION = "version"
ATTR_CONFIG = "config"
ATTR_MATERIALS = "materials"
RUN_FORMAT = "blastsph-run"

# Groups and their attributes.
SNAPSHOTS = "snapshots"
SERIES = "series"
SNAP_TIME = "time"
SNAP_STEP = "step"
SERIES_COLUMNS = "columns"

# Snapshot columns.
ID = "id"
POSITION = "x"  # N x 2
VELOCITY = "v"  # N x 2
DENSITY = "rho"
PRESSURE = "p"
DEVIATORIC = "s"  # N x 4: xx, yy, xy, zz
ENERGY = "e"
MATERIAL = "material"
OWNER = "owner"
# Material history columns (zero where a material has no such slot).
DAMAGE = "damage"
CRACK = "crack"
PLASTIC_STRAIN = "plastic_strain"
BURN_FRACTION = "burn_fraction"

# Gauge time series: `series/gauges` with a `time` column and, per gauge NAME, the columns
# `NAME.von_mises` (and the stress components `NAME.sxx`, `NAME.syy`, `NAME.sxy`, `NAME.szz`).
GAUGE_SERIES = "gauges"
SERIES_TIME = "time"
GAUGE_VON_MISES = "von_mises"
GAUGE_STRESS = ("sxx", "syy", "sxy", "szz")


def gauge_column(gauge, quantity):
    """Column name of one gauge quantity in the gauge series."""
    return f"{gauge}.{quantity}"
