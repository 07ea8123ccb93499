"""The LS-DYNA deck of `blastsph generate --lsdyna`, read by a keyword reader that shares no
code with the writer: ansys-dyna-core's (PyDyna's) parser, whose keyword classes are generated
from the LS-DYNA keyword manual's card layouts.

Checked on the decks of configs/tiny.toml and of a scene with three holes (two charged, one
with a delay and two detonation points) and one side of each kind, both from lattice layouts
written beside them with `-o` (read with h5py):

- every keyword is one the reader knows, with no unprocessed keyword, no string keyword and no
  warning (a field out of its columns or of the wrong type is a warning there), and no card
  the reader skipped (it writes back at least as many cards as it read);
- nodes: one per particle, at the particle; elements (each card parsed by the reader's
  *ELEMENT_SPH class, which reads one card per keyword): the particle's mass and a part;
- every part links to its *MAT and *SECTION_SPH, and to an *EOS exactly when its material
  needs one; the constants equal configs/materials.toml's (SI) or what they derive to;
- controls, detonations (per hole, lighting that hole's explosive part at its delay), output
  databases with the gauges, the sides' cards;
- the same deck from 2 ranks;
- and the check fails on a deck with one field shifted by a column.

Skipped when the reader is not installed (`pip install ansys-dyna-core`) or the binary is
not built.
"""

import os
import re
import subprocess
import tomllib
import warnings
from pathlib import Path

import h5py
import numpy as np
import pytest

from postprocess import launcher
from postprocess.units import si

dyna = pytest.importorskip(
    "ansys.dyna.core",
    reason="ansys-dyna-core (the independent LS-DYNA keyword reader) is not installed: "
           "pip install ansys-dyna-core to run the deck checks")

REPO = Path(__file__).resolve().parents[2]
BINARY = Path(os.environ.get("BLASTSPH_BIN") or REPO / "target" / "release" / "blastsph")
MATERIALS = tomllib.loads((REPO / "configs" / "materials.toml").read_text())

pytestmark = pytest.mark.skipif(
    not BINARY.exists(),
    reason=f"blastsph binary {BINARY} not found: build it (cargo build --release) or set BLASTSPH_BIN")

# The scene shared with src/io/lsdyna/scene_tests.rs.
MULTI = (REPO / "tests" / "data" / "lsdyna_multi.toml").read_text()

# The reader's class for each keyword the deck may hold.
CLASSES = {
    "CONTROL_TERMINATION": "ControlTermination", "CONTROL_TIMESTEP": "ControlTimestep",
    "CONTROL_SPH": "ControlSph", "MAT_JOHNSON_HOLMQUIST_CERAMICS": "MatJohnsonHolmquistCeramics",
    "MAT_HIGH_EXPLOSIVE_BURN": "MatHighExplosiveBurn", "EOS_JWL": "EosJwl",
    "MAT_PLASTIC_KINEMATIC": "MatPlasticKinematic", "MAT_NULL": "MatNull",
    "EOS_LINEAR_POLYNOMIAL": "EosLinearPolynomial", "MAT_ELASTIC": "MatElastic",
    "PART": "Part", "SECTION_SPH": "SectionSph", "INITIAL_DETONATION": "InitialDetonation",
    "DATABASE_BINARY_D3PLOT": "DatabaseBinaryD3Plot", "DATABASE_GLSTAT": "DatabaseGlstat",
    "DATABASE_MATSUM": "DatabaseMatsum", "DATABASE_NODOUT": "DatabaseNodout",
    "DATABASE_SPHOUT": "DatabaseSphout", "DATABASE_HISTORY_NODE_ID": "DatabaseHistoryNodeId",
    "DATABASE_HISTORY_SPH": "DatabaseHistorySph",
    "BOUNDARY_SPH_NON_REFLECTING": "BoundarySphNonReflecting",
    "BOUNDARY_SPH_SYMMETRY_PLANE": "BoundarySphSymmetryPlane", "SET_NODE_LIST": "SetNodeList",
    "BOUNDARY_SPC_SET": "BoundarySpcSet", "NODE": "Node", "ELEMENT_SPH": "ElementSph",
}


def generate(folder, config, ranks=1):
    """The deck and layout file of `config`'s lattice layout."""
    deck, layout = folder / f"{config.stem}-{ranks}.k", folder / f"{config.stem}-{ranks}.h5"
    env = launcher.env()
    mpirun = launcher.mpirun(ranks) if ranks > 1 else []
    subprocess.run(mpirun + [str(BINARY), "generate", str(config), "--method", "lattice",
                               "-o", str(layout), "--lsdyna", str(deck), "--quiet"],
                   check=True, env=env, timeout=300)
    return deck, layout


@pytest.fixture(scope="module")
def decks(tmp_path_factory):
    folder = tmp_path_factory.mktemp("lsdyna")
    materials = repr(str(REPO / "configs" / "materials.toml"))
    tiny = folder / "tiny.toml"
    tiny.write_text((REPO / "configs" / "tiny.toml").read_text()
                    .replace('"materials.toml"', materials))
    multi = folder / "multi.toml"
    multi.write_text(MULTI.replace('"../../configs/materials.toml"', materials))
    return {name: (tomllib.loads(path.read_text()), *generate(folder, path))
            for name, path in (("tiny", tiny), ("multi", multi))}


def load(path):
    """The deck as the reader loads it; fails on anything it did not take as a typed keyword."""
    deck = dyna.Deck()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = deck.import_file(str(path))
    assert result.get_summary() == "", result.get_summary()
    assert not result.warnings, result.warnings
    assert not [w for w in caught if "dyna" in str(w.filename)], [str(w.message) for w in caught]
    assert deck.string_keywords == [], deck.string_keywords[:3]
    return deck


def blocks(text):
    """(keyword, data lines) of each keyword of the deck text, in order."""
    out = []
    for block in re.split(r"(?m)^(?=\*)", text):
        if block.startswith("*"):
            lines = block.splitlines()
            data = [ln for ln in lines[1:] if ln.strip() and not ln.startswith("$")]
            out.append((lines[0][1:].strip(), data))
    return out


def close(a, b, rel=1e-5):
    return abs(a - b) <= rel * max(abs(a), abs(b)) or a == b


def kwds(deck, name):
    return [k for k in deck.all_keywords if type(k).__name__ == CLASSES[name]]


def check_deck(path, layout_path, config):
    """Every check of the module docstring on one deck."""
    text = Path(path).read_text()
    deck = load(path)
    assert deck.title == f"blastsph scene {config['scene']['name']}"
    # Each keyword of the text is one typed keyword of the reader, in order, and the reader
    # skipped no card (it writes back at least the cards it read; *ELEMENT_SPH aside).
    found = blocks(text)
    typed = [(name, data) for name, data in found if name not in ("KEYWORD", "TITLE", "END")]
    assert len(typed) == len(deck.all_keywords)
    for (name, data), kw in zip(typed, deck.all_keywords):
        assert type(kw).__name__ == CLASSES[name], (name, type(kw).__name__)
        if name != "ELEMENT_SPH":
            back = [ln for ln in kw.write().splitlines()[1:] if ln.strip() and not ln.startswith("$")]
            assert len(back) >= len(data), (name, data, back)

    with h5py.File(layout_path, "r") as f:
        ids, x, mass, material = f["id"][...], f["x"][...], f["mass"][...], f["material"][...]
        materials = [m.decode() if isinstance(m, bytes) else str(m) for m in f.attrs["materials"]]
    order = np.argsort(ids)
    ids, x, mass, material = ids[order], x[order], mass[order], material[order]

    # Nodes: one per particle, at the particle.
    (node,) = kwds(deck, "NODE")
    nodes = node.nodes
    assert len(nodes) == len(ids)
    assert np.array_equal(nodes["nid"].to_numpy(), ids + 1)
    assert np.allclose(nodes["x"], x[:, 0], rtol=1e-8, atol=1e-12)
    assert np.allclose(nodes["y"], x[:, 1], rtol=1e-8, atol=1e-12)
    assert np.all(nodes["z"] == 0.0)
    # Elements, each card read by the reader's *ELEMENT_SPH class.
    element_lines = next(data for name, data in found if name == "ELEMENT_SPH")
    assert len(element_lines) == len(ids)
    elements = []
    for line in element_lines:
        e = dyna.keywords.ElementSph()
        e.loads("*ELEMENT_SPH\n" + line)
        elements.append((e.nid, e.pid, e.mass))
    nid, pid, m = (np.array(c) for c in zip(*elements))
    assert np.array_equal(nid, ids + 1)
    assert np.allclose(m, mass, rtol=1e-8)

    # Parts: each with its material, section and (exactly when needed) EOS.
    parts = {}
    for kw in kwds(deck, "PART"):
        for row in kw.parts.itertuples():
            parts[int(row.pid)] = row
            mat = kw.get_mid_link(int(row.pid))
            assert mat is not None, f"part {row.pid}: no *MAT {row.mid}"
            assert deck.get_section_by_id(int(row.secid)) is not None, f"part {row.pid}"
            needs_eos = type(mat).__name__ in ("MatHighExplosiveBurn", "MatNull")
            eos = [e for e in deck.get_kwds_by_type("EOS") if e.eosid == row.eosid]
            assert (row.eosid != 0) == needs_eos and len(eos) == needs_eos, row
    assert set(np.unique(pid)) <= set(parts), "every element's part exists"
    # A particle's part is its material's, or its hole's explosive part.
    for p in np.unique(pid):
        assert np.all(material[pid == p] == parts[int(p)].mid - 1)
    mats = {k.mid: k for k in deck.get_kwds_by_type("MAT")}
    assert len(mats) == len(materials)

    # Constants: configs/materials.toml in SI (or what the deck derives from it).
    for index, name in enumerate(materials):
        table, mat = MATERIALS[name], mats[index + 1]
        assert close(mat.ro, si(table["density"]))
        if table["model"] == "jh2":
            for field, key in (("g", "shear_modulus"), ("a", "a"), ("b", "b"), ("c", "c"),
                               ("m", "m"), ("n", "n"), ("epsi", "eps0"), ("t", "t"),
                               ("sfmax", "sfmax"), ("hel", "hel"), ("phel", "p_hel"),
                               ("beta", "beta"), ("d1", "d1"), ("d2", "d2"), ("k1", "k1"),
                               ("k2", "k2"), ("k3", "k3"), ("fs", "fs")):
                assert close(getattr(mat, field), si(table[key])), (name, field)
        elif table["model"] == "jwl":
            assert close(mat.d, si(table["detonation_velocity"]))
            assert close(mat.pcj, 7.141e9, 1e-3), "P_CJ the JWL implies"
            assert mat.beta == 0.0
            (jwl,) = [e for e in deck.get_kwds_by_type("EOS") if e.eosid == index + 1]
            for field, key in (("a", "a"), ("b", "b"), ("r1", "r1"), ("r2", "r2"),
                               ("omeg", "omega"), ("e0", "e0")):
                assert close(getattr(jwl, field), si(table[key])), (name, field)
            assert jwl.vo == 1.0
        elif table["model"] == "plastic_kinematic":
            g, nu = si(table["shear_modulus"]), table["poisson_ratio"]
            assert close(mat.e, 2 * g * (1 + nu)) and close(mat.pr, nu)
            assert close(mat.sigy, si(table["yield_stress"]))
            assert mat.etan == 0.0 and mat.beta == table["beta"] and mat.src == 0.0
        elif table["model"] == "ideal_gas":
            p0, g1 = si(table["pressure"]), table["gamma"] - 1
            (poly,) = [e for e in deck.get_kwds_by_type("EOS") if e.eosid == index + 1]
            assert close(mat.pc, -p0) and close(poly.c0, -p0)
            assert close(poly.c4, g1) and close(poly.c5, g1) and poly.c1 == 0.0
            assert close(poly.e0, p0 / g1) and poly.v0 == 1.0

    # Controls.
    run = config["run"]
    (term,) = kwds(deck, "CONTROL_TERMINATION")
    assert close(term.endtim, si(run["end_time"]))
    (sph,) = kwds(deck, "CONTROL_SPH")
    assert sph.idim == 2 and sph.form == 0 and sph.ierod == 0
    # A fluid part (one with an *EOS) has its h follow the density (run.fluid_h's default,
    # "density": LS-DYNA's HMIN 0.2, HMAX the cap ratio 8); a solid's stays (1, 1).
    fluid_sections = {int(row.secid) for row in parts.values() if row.eosid != 0}
    for sec in kwds(deck, "SECTION_SPH"):
        expected = (0.2, 8.0) if int(sec.secid) in fluid_sections else (1.0, 1.0)
        assert sec.cslh == 1.2 and sec.sphkern == 0
        assert (sec.hmin, sec.hmax) == expected, (sec.secid, sec.hmin, sec.hmax)
        assert close(sec.sphini, 1.2 * 2e-3)
    (d3plot,) = kwds(deck, "DATABASE_BINARY_D3PLOT")
    assert close(d3plot.dt, si(run["output_interval"]))

    # Detonations: per charged hole, its points, its explosive part, its delay.
    dets = kwds(deck, "INITIAL_DETONATION")
    charged = [h for h in config["holes"] if h["charge"] != "empty"]
    expect = [(si(p[0]), si(p[1]), si(h.get("delay", "0 s")))
              for h in charged for p in h.get("detonation", [h["centre"]])]
    got = [v for d in dets for v in (d.x, d.y, d.lt)]
    assert got == pytest.approx([v for e in expect for v in e], rel=1e-6, abs=1e-12)
    explosive = [p for p, row in parts.items() if type(mats[row.mid]).__name__ == "MatHighExplosiveBurn"]
    assert sorted({d.pid for d in dets}) == sorted(explosive) and len(explosive) == len(charged)

    # Gauges: the particle nearest each point, in nodout (with its name) and sphout.
    gauges = run.get("gauges", [])
    nodes_out = kwds(deck, "DATABASE_HISTORY_NODE_ID")
    assert [k.heading for k in nodes_out] == [g["name"] for g in gauges]
    sph_ids = [getattr(k, f"id{i}") for k in kwds(deck, "DATABASE_HISTORY_SPH") for i in range(1, 9)]
    assert [i for i in sph_ids if i] == [k.id1 for k in nodes_out]
    for g, k in zip(gauges, nodes_out):
        at = np.array([si(g["at"][0]), si(g["at"][1])])
        d = np.hypot(*(x - at).T)
        assert d[np.searchsorted(ids, k.id1 - 1)] == d.min(), g["name"]

    # Sides.
    kinds = {b["side"]: b["kind"] for b in run.get("boundaries", [])}
    assert len(kwds(deck, "BOUNDARY_SPH_NON_REFLECTING")) == list(kinds.values()).count("absorbing")
    assert len(kwds(deck, "BOUNDARY_SPH_SYMMETRY_PLANE")) == list(kinds.values()).count("symmetry")
    if "fixed" in kinds.values():
        (nset,) = kwds(deck, "SET_NODE_LIST")
        (spc,) = kwds(deck, "BOUNDARY_SPC_SET")
        assert spc.nsid == nset.sid and (spc.dofx, spc.dofy, spc.dofz) == (1, 1, 1)
        right = si(config["domain"]["hi"][0])
        near = ids[right - x[:, 0] < 2 * 1.2 * 2e-3] + 1
        assert sorted(int(n) for n in nset.nodes) == sorted(int(n) for n in near)


@pytest.mark.parametrize("name", ["tiny", "multi"])
def test_reader_loads_the_deck(decks, name):
    config, deck, layout = decks[name]
    check_deck(deck, layout, config)


def test_deck_does_not_depend_on_ranks(decks, tmp_path):
    if not launcher.command():
        pytest.skip("mpirun not found: the 2-rank deck is not made")
    config, deck, _ = decks["multi"]
    path = tmp_path / "multi.toml"
    path.write_text(MULTI.replace('"../../configs/materials.toml"', repr(str(REPO / "configs" / "materials.toml"))))
    deck2, _ = generate(tmp_path, path, ranks=2)
    assert deck2.read_text() == deck.read_text()


def test_check_fails_on_a_shifted_field(decks, tmp_path):
    config, deck, layout = decks["tiny"]
    text = deck.read_text()
    # The JH-2 card 1 with RO and G run together at the right of their 20 columns
    # ("       2773.02.49E10"): RO reads 277 and G is no number. (A field moved within its own
    # columns reads the same, to the reader as to LS-DYNA.)
    card = re.search(r"(?m)^\*MAT_JOHNSON_HOLMQUIST_CERAMICS\n(?:\$.*\n)*(.*)\n", text).group(1)
    shifted = card[:10] + card[10:30].replace(" ", "").rjust(20) + card[30:]
    assert shifted != card
    bad = tmp_path / "shifted.k"
    bad.write_text(text.replace(card, shifted, 1))
    with pytest.raises(AssertionError):
        check_deck(bad, layout, config)
