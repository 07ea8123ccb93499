//! Unit tests of the LS-DYNA deck of configs/tiny.toml and of the number formats: the deck
//! read back by `deck_reader` (every card's fields at their columns), then checked against the
//! scene: nodes = particles, every part with a material and a section, constants as parsed,
//! controls, the detonation, the gauges.

use super::deck_reader::*;
use super::*;
use std::collections::BTreeMap;

#[test]
fn reals_fit_their_fields() {
    for v in [
        0.0,
        1.0,
        -1.0,
        1.234567891e-3,
        -9.87654321e-300,
        6.02e23,
        1e100,
        -2.49e10,
    ] {
        let s = e16(v);
        assert_eq!(s.len(), 16, "{s:?}");
        let back: f64 = s.trim().parse().unwrap();
        assert!(close(back, v, 1e-8), "{v} -> {s}");
    }
    for v in [
        0.0,
        1.2,
        2.0,
        -1.0,
        1e20,
        2773.0,
        2.49e10,
        -1.0e5,
        7.14123456e9,
        1.225,
        6.18e-5,
        -9.87654321e-3,
        1.0 / 3.0,
        -2.0 / 3.0e-7,
        123456.789,
        0.057,
    ] {
        let s = f10(v);
        assert_eq!(s.len(), 10, "{v} -> {s:?}");
        let back: f64 = s.trim().parse().unwrap();
        assert!(close(back, v, 5e-6), "{v} -> {s}");
    }
    assert_eq!(f10(1.2), "       1.2");
    assert_eq!(f10(2.0), "       2.0");
    // Each digit of the exponent costs one of the mantissa.
    assert_eq!(f10(-9.87654321e-30), "-9.877E-30");
    assert_eq!(f10(-9.87654321e-300), "-9.88E-300");
    assert_eq!(f10(1.4 - 1.0), "       0.4");
    assert_eq!(f10(61.7e6), "    6.17E7");
    assert_eq!(f10(1200.0), "    1200.0");
    // A blank before each field when 9 columns hold the value to 1e-6.
    assert_eq!(f10(7.140703456e9), "  7.1407E9");
}

#[test]
fn tiny_deck_reads_back_card_by_card() {
    let cfg = config_from(&tiny_text());
    let (text, layout) = deck_of(&cfg);
    let deck = read_deck(&text);
    assert_eq!(deck.first().map(|k| k.name.as_str()), Some("KEYWORD"));
    assert_eq!(deck.last().map(|k| k.name.as_str()), Some("END"));

    // Nodes: one per particle, id = particle id + 1, at the particle.
    let n = layout.len();
    let nodes = &one(&deck, "NODE").cards;
    let elements = &one(&deck, "ELEMENT_SPH").cards;
    assert_eq!(nodes.len(), n);
    assert_eq!(elements.len(), n);
    let row_of: BTreeMap<u64, usize> = layout
        .id
        .iter()
        .enumerate()
        .map(|(r, &id)| (id, r))
        .collect();
    let node = one(&deck, "NODE");
    let element = one(&deck, "ELEMENT_SPH");
    for k in 0..n {
        let nid = node.int(k, "nid");
        let row = row_of[&(nid as u64 - 1)];
        assert!(close(node.real(k, "x"), layout.x[row][0], 1e-8));
        assert!(close(node.real(k, "y"), layout.x[row][1], 1e-8));
        assert_eq!(node.real(k, "z"), 0.0);
        assert_eq!(element.int(k, "nid"), nid);
        assert!(close(element.real(k, "mass"), layout.mass[row], 1e-8));
    }

    // Every element's part exists, every part has its section and material, every material
    // that needs an EOS has one, and each *MAT id is defined once.
    let mats: BTreeMap<i64, &str> = deck
        .iter()
        .filter(|k| k.name.starts_with("MAT_"))
        .map(|k| (k.int(0, "mid"), k.name.as_str()))
        .collect();
    assert_eq!(
        mats.len(),
        deck.iter().filter(|k| k.name.starts_with("MAT_")).count()
    );
    let eos: Vec<i64> = deck
        .iter()
        .filter(|k| k.name.starts_with("EOS_"))
        .map(|k| k.int(0, "eosid"))
        .collect();
    let sections: Vec<i64> = all(&deck, "SECTION_SPH")
        .iter()
        .map(|k| k.int(0, "secid"))
        .collect();
    let parts: BTreeMap<i64, (i64, i64, i64, String)> = all(&deck, "PART")
        .iter()
        .map(|k| {
            let Some(Value::Text(h)) = k.cards[0].get("heading") else {
                panic!("heading")
            };
            (
                k.int(1, "pid"),
                (
                    k.int(1, "secid"),
                    k.int(1, "mid"),
                    k.int(1, "eosid"),
                    h.clone(),
                ),
            )
        })
        .collect();
    assert_eq!(
        parts.len(),
        layout.materials.len(),
        "one part per material (one charged hole)"
    );
    for (pid, (secid, mid, eosid, _)) in &parts {
        assert!(sections.contains(secid), "part {pid}: section {secid}");
        let mat = mats
            .get(mid)
            .unwrap_or_else(|| panic!("part {pid}: material {mid}"));
        let needs_eos = matches!(*mat, "MAT_HIGH_EXPLOSIVE_BURN" | "MAT_NULL");
        assert_eq!(*eosid != 0, needs_eos, "part {pid} ({mat}): eosid {eosid}");
        assert!(
            *eosid == 0 || eos.contains(eosid),
            "part {pid}: EOS {eosid}"
        );
    }
    for k in 0..n {
        assert!(parts.contains_key(&element.int(k, "pid")));
    }
    // Particles keep their material: part = material index + 1 here.
    for k in 0..n {
        let row = row_of[&(node.int(k, "nid") as u64 - 1)];
        assert_eq!(element.int(k, "pid"), layout.material[row] as i64 + 1);
    }

    // Constants as parsed from configs/materials.toml.
    let idx = |name: &str| part_of(&layout, name);
    let by_mid = |name: &str, mid: i64| -> &Keyword {
        deck.iter()
            .find(|k| k.name == name && k.int(0, "mid") == mid)
            .unwrap()
    };
    let granite = by_mid("MAT_JOHNSON_HOLMQUIST_CERAMICS", idx("granite"));
    for (card, field, v) in [
        (0, "ro", 2773.0),
        (0, "g", 24.9e9),
        (0, "a", 1.44),
        (0, "b", 0.48),
        (0, "c", 0.005),
        (0, "m", 0.78),
        (0, "n", 0.78),
        (1, "epsi", 1.0),
        (1, "t", 48e6),
        (1, "sfmax", 0.2),
        (1, "hel", 4.5e9),
        (1, "phel", 2.67e9),
        (1, "beta", 1.0),
        (2, "d1", 0.005),
        (2, "d2", 0.7),
        (2, "k1", 47.2e9),
        (2, "k2", 0.0),
        (2, "k3", 0.0),
        (2, "fs", 1.5),
    ] {
        assert!(close(granite.real(card, field), v, 1e-6), "granite {field}");
    }
    let emulsion = by_mid("MAT_HIGH_EXPLOSIVE_BURN", idx("emulsion"));
    assert!(close(emulsion.real(0, "ro"), 1200.0, 1e-9));
    assert!(close(emulsion.real(0, "d"), 4900.0, 1e-9));
    assert!(
        close(emulsion.real(0, "pcj"), 7.141e9, 1e-3),
        "P_CJ of the JWL"
    );
    assert_eq!(emulsion.real(0, "beta"), 0.0);
    let jwl = deck.iter().find(|k| k.name == "EOS_JWL").unwrap();
    for (field, v) in [
        ("a", 326e9),
        ("b", 5.81e9),
        ("r1", 5.81),
        ("r2", 1.56),
        ("omeg", 0.57),
        ("e0", 2.67e9),
        ("vo", 1.0),
    ] {
        assert!(close(jwl.real(0, field), v, 1e-6), "JWL {field}");
    }
    let pvc = by_mid("MAT_PLASTIC_KINEMATIC", idx("pvc"));
    assert!(
        close(pvc.real(0, "e"), 2.0 * 3.2e9 * 1.32, 1e-6),
        "E from G and nu"
    );
    assert!(close(pvc.real(0, "pr"), 0.32, 1e-9));
    assert!(close(pvc.real(0, "sigy"), 61.7e6, 1e-9));
    assert_eq!(pvc.real(1, "src"), 0.0);
    let air = by_mid("MAT_NULL", idx("air"));
    assert!(close(air.real(0, "pc"), -1e5, 1e-9));
    let poly = deck
        .iter()
        .find(|k| k.name == "EOS_LINEAR_POLYNOMIAL")
        .unwrap();
    assert!(close(poly.real(0, "c0"), -1e5, 1e-9));
    assert!(close(poly.real(0, "c4"), 0.4, 1e-9) && close(poly.real(0, "c5"), 0.4, 1e-9));
    assert!(
        close(poly.real(1, "e0"), 1e5 / 0.4, 1e-6),
        "E0 = p0 / (gamma - 1)"
    );

    // Controls: end time, 2-D plane strain, the run's h/dx; constant h for the solids (lattice:
    // SPHINI = h), h following the density for the fluids (`run.fluid_h` defaults to
    // "density": HMIN 0.2, HMAX the cap ratio, 8).
    assert!(close(
        one(&deck, "CONTROL_TERMINATION").real(0, "endtim"),
        5e-5,
        1e-9
    ));
    assert!(close(
        one(&deck, "CONTROL_TERMINATION").real(0, "dtmin"),
        cfg.run.min_dt_fraction,
        1e-9
    ));
    assert!(close(
        one(&deck, "CONTROL_TIMESTEP").real(0, "tssfac"),
        cfg.run.cfl,
        1e-9
    ));
    assert_eq!(one(&deck, "CONTROL_SPH").int(0, "idim"), 2);
    for s in all(&deck, "SECTION_SPH") {
        assert_eq!(s.real(0, "cslh"), cfg.run.sph.h_over_dx);
        let part = s.int(0, "secid");
        let fluid = ["emulsion", "air"]
            .iter()
            .any(|m| layout.materials.iter().any(|n| n == m) && idx(m) == part);
        let expected = if fluid { (0.2, 8.0) } else { (1.0, 1.0) };
        assert_eq!(
            (s.real(0, "hmin"), s.real(0, "hmax")),
            expected,
            "part {part}"
        );
        assert!(close(
            s.real(0, "sphini"),
            cfg.run.sph.h_over_dx * 2e-3,
            1e-9
        ));
    }

    // One detonation at the hole's centre, lighting the explosive's part at its delay.
    let det = one(&deck, "INITIAL_DETONATION");
    assert_eq!(det.int(0, "pid"), idx("emulsion"));
    assert_eq!(
        (det.real(0, "x"), det.real(0, "y"), det.real(0, "lt")),
        (0.0, 0.0, 0.0)
    );

    // Gauges: the particle nearest each point, as node and SPH histories.
    let gauge_nodes: Vec<i64> = all(&deck, "DATABASE_HISTORY_NODE_ID")
        .iter()
        .map(|k| k.int(0, "id1"))
        .collect();
    assert_eq!(gauge_nodes.len(), 2);
    let sph = one(&deck, "DATABASE_HISTORY_SPH");
    for (i, g) in cfg.run.gauges.iter().enumerate() {
        let d = |r: usize| (layout.x[r][0] - g.at[0]).hypot(layout.x[r][1] - g.at[1]);
        let best = (0..n).map(d).fold(f64::INFINITY, f64::min);
        let row = row_of[&(gauge_nodes[i] as u64 - 1)];
        assert_eq!(d(row), best, "gauge {}", g.name);
        assert_eq!(sph.int(0, &format!("id{}", i + 1)), gauge_nodes[i]);
    }
    assert!(text.contains(&format!("{:>10}shaped\n", gauge_nodes[0])));
    for k in [
        "DATABASE_BINARY_D3PLOT",
        "DATABASE_GLSTAT",
        "DATABASE_MATSUM",
        "DATABASE_NODOUT",
        "DATABASE_SPHOUT",
    ] {
        one(&deck, k);
    }
    assert!(close(
        one(&deck, "DATABASE_BINARY_D3PLOT").real(0, "dt"),
        1e-5,
        1e-9
    ));
    // tiny.toml has no boundaries: none written.
    assert!(!text.contains("*BOUNDARY"));
}

#[test]
fn the_reader_refuses_a_broken_deck() {
    let cfg = config_from(&tiny_text());
    let (text, _) = deck_of(&cfg);
    let first_node = text.lines().skip_while(|l| *l != "*NODE").nth(2).unwrap();
    let broken = [
        // An unknown keyword.
        text.replacen("*MAT_NULL", "*MAT_NULLX", 1),
        // A node id two columns to the right: it runs into x. (A field moved within its own
        // columns reads the same, as in LS-DYNA.)
        text.replacen(first_node, &format!("  {}", first_node.trim_end()), 1),
        // A real where the termination card has an integer (ENDCYC).
        text.replacen(
            "*CONTROL_TERMINATION\n",
            "*CONTROL_TERMINATION\n      5e-5       1.5\n",
            1,
        ),
        // One card too many.
        text.replacen(
            "*DATABASE_GLSTAT\n",
            "*DATABASE_GLSTAT\n       0.1\n       0.1\n",
            1,
        ),
    ];
    for (k, t) in broken.iter().enumerate() {
        assert_ne!(t, &text, "mutation {k} changed nothing");
        let quiet = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let read = std::panic::catch_unwind(|| read_deck(t));
        std::panic::set_hook(quiet);
        assert!(read.is_err(), "mutation {k} was read");
    }
}

#[test]
fn the_fluid_h_mode_sets_the_fluid_sections_h_range() {
    // "expand": h never below its initial value (HMIN 1), the cap as HMAX; "fixed": 1 and 1.
    for (mode, expected) in [("expand", (1.0, 8.0)), ("fixed", (1.0, 1.0))] {
        let text = tiny_text().replacen("[run]\n", &format!("[run]\nfluid_h = \"{mode}\"\n"), 1);
        let cfg = config_from(&text);
        let (deck_text, layout) = deck_of(&cfg);
        let deck = read_deck(&deck_text);
        let explosive = part_of(&layout, "emulsion");
        let s = all(&deck, "SECTION_SPH")
            .into_iter()
            .find(|s| s.int(0, "secid") == explosive)
            .unwrap();
        assert_eq!((s.real(0, "hmin"), s.real(0, "hmax")), expected, "{mode}");
    }
}
