//! A fixed-width reader of the deck for the unit tests, written from the LS-DYNA keyword
//! manual's card layouts (every field at its columns, of its type), and the tests' helpers.

use super::*;
use crate::config::LayoutMethod;
use crate::parallel::Serial;
use std::collections::BTreeMap;

/// A field of a card layout: name, type (I integer, R real, A text) and width in columns.
pub(super) type Spec = (&'static str, char, usize);

pub(super) const ID8: &[Spec] = &[
    ("id1", 'I', 10),
    ("id2", 'I', 10),
    ("id3", 'I', 10),
    ("id4", 'I', 10),
    ("id5", 'I', 10),
    ("id6", 'I', 10),
    ("id7", 'I', 10),
    ("id8", 'I', 10),
];
pub(super) const NID8: &[Spec] = &[
    ("nid1", 'I', 10),
    ("nid2", 'I', 10),
    ("nid3", 'I', 10),
    ("nid4", 'I', 10),
    ("nid5", 'I', 10),
    ("nid6", 'I', 10),
    ("nid7", 'I', 10),
    ("nid8", 'I', 10),
];
pub(super) const ASCII: &[Spec] = &[
    ("dt", 'R', 10),
    ("binary", 'I', 10),
    ("lcur", 'I', 10),
    ("ioopt", 'I', 10),
];
pub(super) const PLANE: &[Spec] = &[
    ("vtx", 'R', 10),
    ("vty", 'R', 10),
    ("vtz", 'R', 10),
    ("vhx", 'R', 10),
    ("vhy", 'R', 10),
    ("vhz", 'R', 10),
];

/// The card layouts of every keyword the deck may hold (LS-DYNA Keyword User's Manual), and
/// whether the last card repeats (a list).
pub(super) fn layout(keyword: &str) -> Option<(Vec<&'static [Spec]>, bool)> {
    let cards: Vec<&'static [Spec]> = match keyword {
        "KEYWORD" | "END" => vec![],
        "TITLE" => vec![&[("title", 'A', 80)]],
        "CONTROL_TERMINATION" => vec![&[
            ("endtim", 'R', 10),
            ("endcyc", 'I', 10),
            ("dtmin", 'R', 10),
            ("endeng", 'R', 10),
            ("endmas", 'R', 10),
            ("nosol", 'I', 10),
        ]],
        "CONTROL_TIMESTEP" => vec![&[
            ("dtinit", 'R', 10),
            ("tssfac", 'R', 10),
            ("isdo", 'I', 10),
            ("tslimt", 'R', 10),
            ("dt2ms", 'R', 10),
            ("lctm", 'I', 10),
            ("erode", 'I', 10),
            ("ms1st", 'I', 10),
        ]],
        "CONTROL_SPH" => vec![
            &[
                ("ncbs", 'I', 10),
                ("boxid", 'I', 10),
                ("dt", 'R', 10),
                ("idim", 'I', 10),
                ("nmneigh", 'I', 10),
                ("form", 'I', 10),
                ("start", 'R', 10),
                ("maxv", 'R', 10),
            ],
            &[
                ("cont", 'I', 10),
                ("deriv", 'I', 10),
                ("ini", 'I', 10),
                ("ishow", 'I', 10),
                ("ierod", 'I', 10),
                ("icont", 'I', 10),
                ("iavis", 'I', 10),
                ("isymp", 'I', 10),
            ],
        ],
        "MAT_JOHNSON_HOLMQUIST_CERAMICS" => vec![
            &[
                ("mid", 'I', 10),
                ("ro", 'R', 10),
                ("g", 'R', 10),
                ("a", 'R', 10),
                ("b", 'R', 10),
                ("c", 'R', 10),
                ("m", 'R', 10),
                ("n", 'R', 10),
            ],
            &[
                ("epsi", 'R', 10),
                ("t", 'R', 10),
                ("sfmax", 'R', 10),
                ("hel", 'R', 10),
                ("phel", 'R', 10),
                ("beta", 'R', 10),
            ],
            &[
                ("d1", 'R', 10),
                ("d2", 'R', 10),
                ("k1", 'R', 10),
                ("k2", 'R', 10),
                ("k3", 'R', 10),
                ("fs", 'R', 10),
            ],
        ],
        "MAT_HIGH_EXPLOSIVE_BURN" => vec![&[
            ("mid", 'I', 10),
            ("ro", 'R', 10),
            ("d", 'R', 10),
            ("pcj", 'R', 10),
            ("beta", 'R', 10),
            ("k", 'R', 10),
            ("g", 'R', 10),
            ("sigy", 'R', 10),
        ]],
        "EOS_JWL" => vec![&[
            ("eosid", 'I', 10),
            ("a", 'R', 10),
            ("b", 'R', 10),
            ("r1", 'R', 10),
            ("r2", 'R', 10),
            ("omeg", 'R', 10),
            ("e0", 'R', 10),
            ("vo", 'R', 10),
        ]],
        "MAT_PLASTIC_KINEMATIC" => vec![
            &[
                ("mid", 'I', 10),
                ("ro", 'R', 10),
                ("e", 'R', 10),
                ("pr", 'R', 10),
                ("sigy", 'R', 10),
                ("etan", 'R', 10),
                ("beta", 'R', 10),
            ],
            &[
                ("src", 'R', 10),
                ("srp", 'R', 10),
                ("fs", 'R', 10),
                ("vp", 'R', 10),
            ],
        ],
        "MAT_NULL" => vec![&[
            ("mid", 'I', 10),
            ("ro", 'R', 10),
            ("pc", 'R', 10),
            ("mu", 'R', 10),
            ("terod", 'R', 10),
            ("cerod", 'R', 10),
            ("ym", 'R', 10),
            ("pr", 'R', 10),
        ]],
        "EOS_LINEAR_POLYNOMIAL" => vec![
            &[
                ("eosid", 'I', 10),
                ("c0", 'R', 10),
                ("c1", 'R', 10),
                ("c2", 'R', 10),
                ("c3", 'R', 10),
                ("c4", 'R', 10),
                ("c5", 'R', 10),
                ("c6", 'R', 10),
            ],
            &[("e0", 'R', 10), ("v0", 'R', 10)],
        ],
        "MAT_ELASTIC" => vec![&[
            ("mid", 'I', 10),
            ("ro", 'R', 10),
            ("e", 'R', 10),
            ("pr", 'R', 10),
            ("da", 'R', 10),
            ("db", 'R', 10),
        ]],
        "PART" => vec![
            &[("heading", 'A', 70)],
            &[
                ("pid", 'I', 10),
                ("secid", 'I', 10),
                ("mid", 'I', 10),
                ("eosid", 'I', 10),
                ("hgid", 'I', 10),
                ("grav", 'I', 10),
                ("adpopt", 'I', 10),
                ("tmid", 'I', 10),
            ],
        ],
        "SECTION_SPH" => vec![&[
            ("secid", 'I', 10),
            ("cslh", 'R', 10),
            ("hmin", 'R', 10),
            ("hmax", 'R', 10),
            ("sphini", 'R', 10),
            ("death", 'R', 10),
            ("start", 'R', 10),
            ("sphkern", 'I', 10),
        ]],
        "INITIAL_DETONATION" => vec![&[
            ("pid", 'I', 10),
            ("x", 'R', 10),
            ("y", 'R', 10),
            ("z", 'R', 10),
            ("lt", 'R', 10),
        ]],
        "DATABASE_BINARY_D3PLOT" => vec![&[
            ("dt", 'R', 10),
            ("lcdt", 'I', 10),
            ("beam", 'I', 10),
            ("npltc", 'I', 10),
            ("psetid", 'I', 10),
        ]],
        "DATABASE_GLSTAT" | "DATABASE_MATSUM" | "DATABASE_NODOUT" | "DATABASE_SPHOUT" => {
            vec![ASCII]
        }
        "DATABASE_HISTORY_NODE_ID" => vec![&[("id1", 'I', 10), ("heading", 'A', 70)]],
        "DATABASE_HISTORY_SPH" => vec![ID8],
        "BOUNDARY_SPH_NON_REFLECTING" | "BOUNDARY_SPH_SYMMETRY_PLANE" => vec![PLANE],
        "SET_NODE_LIST" => vec![
            &[
                ("sid", 'I', 10),
                ("da1", 'R', 10),
                ("da2", 'R', 10),
                ("da3", 'R', 10),
                ("da4", 'R', 10),
            ],
            NID8,
        ],
        "BOUNDARY_SPC_SET" => vec![&[
            ("nsid", 'I', 10),
            ("cid", 'I', 10),
            ("dofx", 'I', 10),
            ("dofy", 'I', 10),
            ("dofz", 'I', 10),
            ("dofrx", 'I', 10),
            ("dofry", 'I', 10),
            ("dofrz", 'I', 10),
        ]],
        "NODE" => vec![&[
            ("nid", 'I', 8),
            ("x", 'R', 16),
            ("y", 'R', 16),
            ("z", 'R', 16),
            ("tc", 'I', 8),
            ("rc", 'I', 8),
        ]],
        "ELEMENT_SPH" => vec![&[("nid", 'I', 8), ("pid", 'I', 8), ("mass", 'R', 16)]],
        _ => return None,
    };
    let list = matches!(keyword, "NODE" | "ELEMENT_SPH" | "SET_NODE_LIST");
    Some((cards, list))
}

#[derive(Clone, Debug, PartialEq)]
pub(super) enum Value {
    Int(i64),
    Real(f64),
    Text(String),
}

/// One keyword of the deck, read back: each card's fields by name.
#[derive(Debug)]
pub(super) struct Keyword {
    pub(super) name: String,
    pub(super) cards: Vec<BTreeMap<&'static str, Value>>,
}

impl Keyword {
    pub(super) fn int(&self, card: usize, field: &str) -> i64 {
        match self.cards[card].get(field) {
            Some(Value::Int(i)) => *i,
            v => panic!("*{} card {card} {field}: {v:?}", self.name),
        }
    }
    pub(super) fn real(&self, card: usize, field: &str) -> f64 {
        match self.cards[card].get(field) {
            Some(Value::Real(r)) => *r,
            v => panic!("*{} card {card} {field}: {v:?}", self.name),
        }
    }
}

/// Read a deck by the card layouts: every keyword known, every card's fields at their
/// columns and of their type, no line longer than its layout, the right number of cards, and
/// each `$#` line's names ending at their fields' last columns.
pub(super) fn read_deck(text: &str) -> Vec<Keyword> {
    let mut out: Vec<Keyword> = Vec::new();
    let mut header: Option<&str> = None;
    for (n, line) in text.lines().enumerate() {
        let at = format!("line {}: {line:?}", n + 1);
        if let Some(name) = line.strip_prefix('*') {
            assert!(layout(name).is_some(), "unknown keyword, {at}");
            out.push(Keyword {
                name: name.to_string(),
                cards: Vec::new(),
            });
            continue;
        }
        if line.starts_with("$#") {
            header = Some(line);
            continue;
        }
        if line.starts_with('$') {
            continue;
        }
        let kw = out
            .last_mut()
            .unwrap_or_else(|| panic!("card before any keyword, {at}"));
        let (cards, list) = layout(&kw.name).unwrap();
        let k = kw.cards.len();
        assert!(
            k < cards.len() || list,
            "*{}: one card too many, {at}",
            kw.name
        );
        let spec = cards[k.min(cards.len() - 1)];
        let width: usize = spec.iter().map(|s| s.2).sum();
        assert!(
            line.len() <= width,
            "*{}: {} columns > {width}, {at}",
            kw.name,
            line.len()
        );
        let mut card = BTreeMap::new();
        let mut start = 0;
        for &(name, kind, w) in spec {
            let raw = line.get(start..(start + w).min(line.len())).unwrap_or("");
            start += w;
            let s = raw.trim();
            if s.is_empty() && kind != 'A' {
                continue; // a blank field takes LS-DYNA's default
            }
            let v = match kind {
                'I' => Value::Int(
                    s.parse()
                        .unwrap_or_else(|_| panic!("{name}: {s:?} is no integer, {at}")),
                ),
                'R' => Value::Real(
                    s.parse()
                        .unwrap_or_else(|_| panic!("{name}: {s:?} is no real, {at}")),
                ),
                _ => Value::Text(s.to_string()),
            };
            if kind == 'R' {
                assert!(!s.contains(' '), "{name}: {s:?}, {at}");
            }
            card.insert(name, v);
        }
        if let Some(h) = header.take() {
            // Every name of the `$#` line ends where its field ends (text fields aside).
            let mut end = 0;
            for &(name, kind, w) in spec {
                end += w;
                if kind == 'A' || end > h.len() {
                    continue;
                }
                let cell = h[end.saturating_sub(w)..end]
                    .trim()
                    .trim_start_matches("$#")
                    .trim();
                assert!(
                    cell.is_empty() || cell == name,
                    "header {cell:?} over {name}, {at}"
                );
            }
        }
        kw.cards.push(card);
    }
    for kw in &out {
        let (cards, list) = layout(&kw.name).unwrap();
        let expect = if list { cards.len() - 1 } else { cards.len() };
        assert!(
            kw.cards.len() >= expect,
            "*{}: {} of {expect} cards",
            kw.name,
            kw.cards.len()
        );
    }
    out
}

pub(super) fn all<'a>(deck: &'a [Keyword], name: &str) -> Vec<&'a Keyword> {
    deck.iter().filter(|k| k.name == name).collect()
}

pub(super) fn one<'a>(deck: &'a [Keyword], name: &str) -> &'a Keyword {
    let found = all(deck, name);
    assert_eq!(found.len(), 1, "*{name}");
    found[0]
}

pub(super) fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) || a == b
}

pub(super) fn config_from(text: &str) -> Config {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/test.toml");
    Config::from_text(text, &path).unwrap()
}

pub(super) fn tiny_text() -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/tiny.toml");
    std::fs::read_to_string(path).unwrap()
}

/// The deck of a config's lattice layout, its text and its layout.
pub(super) fn deck_of(config: &Config) -> (String, Layout) {
    let (layout, _) = crate::generation::generate(&Serial, config, LayoutMethod::Lattice).unwrap();
    let path = std::env::temp_dir().join(format!(
        "blastsph-deck-{}-{}.k",
        std::process::id(),
        config.scene.name
    ));
    write_keyword(&Serial, &path, &layout, config).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    (text, layout)
}

/// One particle of each of `cfg`'s materials, `pitch` apart along x at height `y`.
pub(super) fn one_per_material(cfg: &Config, pitch: f64, y: f64) -> Layout {
    let materials = crate::materials::material_names(&cfg.scene);
    let n = materials.len();
    Layout {
        id: (0..n as u64).collect(),
        x: (0..n).map(|i| [i as f64 * pitch, y]).collect(),
        region: vec![0; n],
        material: (0..n as u16).collect(),
        volume: vec![4e-6; n],
        mass: vec![1e-3; n],
        spacing: vec![2e-3; n],
        materials,
    }
}

/// The deck id of material `name`'s part (and *MAT): its position in the layout's materials + 1.
pub(super) fn part_of(layout: &Layout, name: &str) -> i64 {
    layout.materials.iter().position(|m| m == name).unwrap() as i64 + 1
}
