//! Solid particles enclosed by another solid in a run file's last snapshot (the rule of
//! tests/blast_air_gap.rs), with their state and their neighbours' materials.
//! `cargo run --release --example inside_probe -- configs/tiny.toml OUT.h5`
use blastsph::config::Config;
use blastsph::io::read_snapshot;
use blastsph::materials::build_all;
use blastsph::parallel::Serial;
use blastsph::verify::setup::enclosing_materials;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let config = Config::load(std::path::Path::new(&args[0])).unwrap();
    let mats = build_all(&config).unwrap();
    let s = read_snapshot(&Serial, std::path::Path::new(&args[1]), None, |_| true).unwrap();
    let material: Vec<u16> = s
        .values::<i32>("material")
        .unwrap()
        .iter()
        .map(|&m| m as u16)
        .collect();
    let x = s.values::<[f64; 2]>("x").unwrap();
    let id = s.values::<u64>("id").unwrap();
    let p = s.values::<f64>("p").unwrap();
    let rho = s.values::<f64>("rho").unwrap();
    let v = s.values::<[f64; 2]>("v").unwrap();
    let dx = config.scene.particles.spacing;
    let enc = enclosing_materials(x, id, &material, dx);
    for (i, mask) in enc.iter().enumerate() {
        let solid = mats[material[i] as usize].shear_wave_speed(1.0, 0.0) > 0.0;
        if *mask == 0 || !solid {
            continue;
        }
        let near: Vec<String> = (0..x.len())
            .filter(|&j| j != i && (x[i][0] - x[j][0]).hypot(x[i][1] - x[j][1]) < 1.5 * dx)
            .map(|j| {
                format!(
                    "{}@({:.1},{:.1})",
                    mats[material[j] as usize].name(),
                    x[j][0] * 1e3,
                    x[j][1] * 1e3
                )
            })
            .collect();
        println!(
            "id {} {} at ({:.2},{:.2}) mm rho {:.1} p {:.3e} v ({:.1},{:.1}) mask {mask:b} near {near:?}",
            id[i],
            mats[material[i] as usize].name(),
            x[i][0] * 1e3,
            x[i][1] * 1e3,
            rho[i],
            p[i],
            v[i][0],
            v[i][1]
        );
    }
}
