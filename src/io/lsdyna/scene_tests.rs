//! Unit tests of the LS-DYNA deck of a scene with several holes and every kind of side, and
//! of the errors, which name the config item (and the LS-DYNA keyword and field).

use super::deck_reader::*;
use super::*;
use crate::parallel::Serial;

/// Two charged holes with delays and two detonation points, an empty hole, and one side of
/// each kind (shared with postprocess/tests/test_lsdyna_deck.py).
const MULTI: &str = include_str!("../../../tests/data/lsdyna_multi.toml");

/// The MULTI scene, its materials path taken from where the file lies.
fn multi() -> Config {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/lsdyna_multi.toml");
    Config::from_text(MULTI, &path).unwrap()
}

#[test]
fn holes_get_their_own_parts_and_sides_their_cards() {
    let cfg = multi();
    let (text, layout) = deck_of(&cfg);
    let deck = read_deck(&text);
    let m = layout.materials.len();
    let parts = all(&deck, "PART");
    assert_eq!(
        parts.len(),
        m + 1,
        "one more explosive part for the second charged hole"
    );
    let emulsion = part_of(&layout, "emulsion");
    let extra = parts.last().unwrap();
    assert_eq!(
        (extra.int(1, "pid"), extra.int(1, "mid")),
        (m as i64 + 1, emulsion)
    );
    assert_eq!(extra.int(1, "eosid"), emulsion);
    assert_eq!(all(&deck, "SECTION_SPH").len(), m + 1);

    // Detonations: hole 0 at its centre at t = 0, hole 2 at its two points at 25 µs.
    let dets: Vec<(i64, f64, f64, f64)> = all(&deck, "INITIAL_DETONATION")
        .iter()
        .map(|k| {
            (
                k.int(0, "pid"),
                k.real(0, "x"),
                k.real(0, "y"),
                k.real(0, "lt"),
            )
        })
        .collect();
    assert_eq!(
        dets,
        vec![
            (emulsion, 0.0, 0.0, 0.0),
            (m as i64 + 1, 0.12, -0.005, 25e-6),
            (m as i64 + 1, 0.12, 0.005, 25e-6),
        ]
    );
    // The second charge's particles are in its part, the first's in the material's.
    let element = one(&deck, "ELEMENT_SPH");
    let node = one(&deck, "NODE");
    let explosive = layout
        .materials
        .iter()
        .position(|n| n == "emulsion")
        .unwrap() as u16;
    let mut counts = [0; 2];
    for k in 0..layout.len() {
        let x = node.real(k, "x");
        let row = layout
            .id
            .iter()
            .position(|&id| id as i64 + 1 == node.int(k, "nid"))
            .unwrap();
        if layout.material[row] == explosive {
            let pid = element.int(k, "pid");
            let want = if x > 0.06 { m as i64 + 1 } else { emulsion };
            assert_eq!(pid, want, "explosive particle at x = {x}");
            counts[(x > 0.06) as usize] += 1;
        }
    }
    assert!(counts[0] > 0 && counts[1] > 0, "{counts:?}");

    // Sides: absorbing left, symmetry bottom (normals into the body), fixed right.
    let nr = one(&deck, "BOUNDARY_SPH_NON_REFLECTING");
    assert_eq!((nr.real(0, "vtx"), nr.real(0, "vty")), (-0.04, 0.0));
    assert!(nr.real(0, "vhx") > -0.04 && nr.real(0, "vhy") == 0.0);
    let sym = one(&deck, "BOUNDARY_SPH_SYMMETRY_PLANE");
    assert_eq!((sym.real(0, "vtx"), sym.real(0, "vty")), (0.06, -0.04));
    assert!(sym.real(0, "vhy") > -0.04 && sym.real(0, "vhx") == 0.06);
    let set = one(&deck, "SET_NODE_LIST");
    let sid = set.int(0, "sid");
    let mut fixed: Vec<i64> = Vec::new();
    for card in 1..set.cards.len() {
        fixed.extend((1..=8).filter_map(
            |i| match set.cards[card].get(format!("nid{i}").as_str()) {
                Some(Value::Int(v)) => Some(*v),
                _ => None,
            },
        ));
    }
    let expect: Vec<i64> = {
        let mut v: Vec<i64> = (0..layout.len())
            .filter(|&r| 0.16 - layout.x[r][0] < 2.0 * cfg.run.sph.h_over_dx * layout.spacing[r])
            .map(|r| layout.id[r] as i64 + 1)
            .collect();
        v.sort_unstable();
        v
    };
    assert!(!expect.is_empty());
    assert_eq!(fixed, expect, "the nodes within 2h of the fixed side");
    let spc = one(&deck, "BOUNDARY_SPC_SET");
    assert_eq!(spc.int(0, "nsid"), sid);
    assert_eq!(
        (spc.int(0, "dofx"), spc.int(0, "dofy"), spc.int(0, "dofz")),
        (1, 1, 1)
    );
    // One gauge, one history; the Wendland kernel is named as not mapped.
    assert_eq!(all(&deck, "DATABASE_HISTORY_SPH").len(), 1);
    assert!(text.contains("not mapped: run.kernel = \"wendland\""));
}

/// A small layout for the error cases.
fn small_layout() -> Layout {
    Layout {
        id: vec![0, 1],
        x: vec![[0.03, 0.03], [-0.03, 0.03]],
        region: vec![0, 0],
        material: vec![0, 0],
        volume: vec![4e-6; 2],
        mass: vec![2773.0 * 4e-6; 2],
        spacing: vec![2e-3; 2],
        materials: vec!["granite".into()],
    }
}

fn error_of(layout: &Layout, cfg: &Config) -> String {
    let all = gather(&Serial, layout);
    keyword_text(&all, &layout.materials, cfg)
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_input_errors_name_the_field() {
    let base = config_from(&tiny_text());
    let layout = small_layout();
    let check = |cfg: &Config, layout: &Layout, want: &[&str]| {
        let e = error_of(layout, cfg);
        for w in want {
            assert!(e.contains(w), "{e:?} lacks {w:?}");
        }
    };
    // A model the deck has no card for.
    let mut cfg = config_from(&tiny_text());
    cfg.materials
        .get_mut("granite")
        .unwrap()
        .insert("model".into(), "foam".into());
    check(&cfg, &layout, &["materials.granite.model", "foam"]);
    // A constant missing from a material table.
    let mut cfg = config_from(&tiny_text());
    cfg.materials.get_mut("granite").unwrap().remove("k1");
    check(&cfg, &layout, &["materials.granite.k1"]);
    // A material the layout uses but the config lacks.
    let mut cfg = config_from(&tiny_text());
    cfg.materials.remove("granite");
    check(&cfg, &layout, &["materials.granite"]);
    // A value LS-DYNA cannot read: the config item, keyword and field.
    let mut cfg = config_from(&tiny_text());
    cfg.run.end_time = f64::NAN;
    check(
        &cfg,
        &layout,
        &["run.end_time", "*CONTROL_TERMINATION ENDTIM", "NaN"],
    );
    let mut cfg = config_from(&tiny_text());
    cfg.scene.holes[0].delay = f64::INFINITY;
    check(
        &cfg,
        &one_per_material(&base, 1e-3, 0.0),
        &["holes[0]", "*INITIAL_DETONATION LT"],
    );
    // Ids that do not fit the node field, and masses that are not positive.
    let mut big = small_layout();
    big.id[1] = MAX_ID;
    check(&base, &big, &["particle id 99999999", "8-column node id"]);
    let mut massless = small_layout();
    massless.mass[0] = 0.0;
    check(&base, &massless, &["particle 0 has mass 0"]);
    // Not bad: a name longer than a heading is cut to its 70 columns.
    let mut deck = Deck::new(0);
    deck.text(&"x".repeat(100), HEADING);
    assert_eq!(deck.out, format!("{}\n", "x".repeat(70)));
}
