//! Tests of the pair sums: recovered gradients, momentum and energy identities, bits across
//! instruction sets.

use super::*;
use crate::kernel::KernelKind;
use crate::neighbours::NeighbourList;
use crate::solver::state::State;

/// A square lattice patch with a prescribed velocity field.
fn patch(n: usize, dx: f64, v: impl Fn([f64; 2]) -> [f64; 2]) -> State {
    let mut st = State::default();
    for k in 0..n * n {
        let x = [(k % n) as f64 * dx, (k / n) as f64 * dx];
        st.push_partial(k as u64, x, v(x), 1000.0 * dx * dx, 1000.0, 1.3 * dx);
    }
    st.owned = n * n;
    st
}

fn params(correction: bool) -> PairParams {
    PairParams {
        sph: SphParams {
            kernel: KernelKind::CubicSpline,
            h_over_dx: 1.3,
            av_alpha: 1.0,
            av_beta: 2.0,
            artificial_stress: 0.3,
            xsph: 0.0,
            kernel_correction: correction,
        },
        fluid_materials: 0,
        isa: Isa::best(),
    }
}

#[test]
fn linear_velocity_gradient_is_recovered_inside() {
    let (n, dx) = (15, 1e-3);
    let st = patch(n, dx, |x| [2.0 * x[0] + 3.0 * x[1], -x[0] + 0.5 * x[1]]);
    let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * dx);
    let centre = 7 * n + 7;
    let edge = 7 * n;
    let want = [2.0, 3.0, -1.0, 0.5];
    let plain = kinematics(&st, &nl, &params(false));
    // The uncorrected sum carries the lattice's normalisation error (about 1 % here).
    for (a, b) in plain[centre].grad_v.iter().zip(want) {
        assert!(
            (a - b).abs() < 0.02 * b.abs(),
            "interior {:?}",
            plain[centre].grad_v
        );
    }
    // At a free edge only the corrected gradient stays exact.
    let corr = kinematics(&st, &nl, &params(true));
    for (a, b) in corr[edge].rate_grad_v.iter().zip(want) {
        assert!(
            (a - b).abs() < 1e-9,
            "corrected edge {:?}",
            corr[edge].rate_grad_v
        );
    }
    assert!((plain[edge].grad_v[0] - 2.0).abs() > 0.1);
}

#[test]
fn every_instruction_set_gives_the_same_bits() {
    // Across materials, in tension (artificial stress on) and with correction and XSPH,
    // so every branch of the pair terms runs.
    let mut st = two_material_patch(1.2, 340.0);
    for p in st.p.iter_mut() {
        *p = -*p;
    }
    let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * 1e-3);
    let bits = |isa: Isa| {
        let mut prm = PairParams {
            isa,
            ..params(true)
        };
        prm.sph.xsph = 0.5;
        let (f, k) = (forces(&st, &nl, &prm), kinematics(&st, &nl, &prm));
        let mut out = Vec::new();
        for (f, k) in f.iter().zip(&k) {
            out.extend([f.acc[0], f.acc[1], f.de_visc, f.xsph_dv[0], f.xsph_dv[1]]);
            out.extend(k.grad_v.iter().chain(&k.rate_grad_v));
        }
        out.into_iter().map(f64::to_bits).collect::<Vec<_>>()
    };
    let reference = bits(Isa::Baseline);
    assert!(reference.iter().any(|&b| f64::from_bits(b).abs() > 0.0));
    for isa in Isa::available() {
        assert!(bits(isa) == reference, "{isa:?} differs from the baseline");
    }
}

#[test]
fn uniform_pressure_gives_no_interior_force_and_momentum_is_conserved() {
    let (n, dx) = (12, 1e-3);
    let mut st = patch(n, dx, |x| [0.3 * x[1], -0.2 * x[0]]);
    for i in 0..st.len() {
        st.p[i] = 1e6 + 1e5 * st.x[i][0] / dx;
        st.s[i] = [1e4, -2e4, 5e3 * st.x[i][1] / dx, 1e4];
        st.c[i] = 3000.0;
    }
    let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * dx);
    let f = forces(&st, &nl, &params(false));
    // Pairwise antisymmetry: total force vanishes to round-off.
    let total: [f64; 2] = f.iter().enumerate().fold([0.0; 2], |t, (i, o)| {
        [t[0] + st.mass[i] * o.acc[0], t[1] + st.mass[i] * o.acc[1]]
    });
    let scale: f64 = f
        .iter()
        .enumerate()
        .map(|(i, o)| st.mass[i] * o.acc[0].abs())
        .sum();
    assert!(total[0].abs() < 1e-12 * scale && total[1].abs() < 1e-12 * scale);
    // Interior: dv/dt = ∇·σ/ρ = ((−1e5 + 5e3)/dx, 0)/ρ, within the lattice error.
    let c = 6 * n + 6;
    let want = [(-1e5 + 5e3) / dx / 1000.0, 0.0];
    assert!(
        (f[c].acc[0] - want[0]).abs() < 0.02 * want[0].abs(),
        "{:?}",
        f[c].acc
    );
    assert!(
        (f[c].acc[1] - want[1]).abs() < 1e-6 * want[0].abs(),
        "{:?}",
        f[c].acc
    );
}

/// Σ m_i v_i·a_i + Σ V_i σ_i : L_i over a patch, relative to the size of its terms: the
/// discrete energy identity of the pair forms (no viscosity, artificial stress or XSPH).
fn energy_identity_residual(st: &State) -> f64 {
    let mut prm = params(false);
    prm.sph = SphParams {
        av_alpha: 0.0,
        av_beta: 0.0,
        artificial_stress: 0.0,
        ..prm.sph
    };
    let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * 1e-3);
    let (f, k) = (forces(st, &nl, &prm), kinematics(st, &nl, &prm));
    let (mut sum, mut scale) = (0.0, 0.0);
    for i in 0..st.owned {
        let work = st.mass[i] * (st.v[i][0] * f[i].acc[0] + st.v[i][1] * f[i].acc[1]);
        let (s, p, l) = (st.s[i], st.p[i], k[i].grad_v);
        let power =
            st.mass[i] / st.rho[i] * ((s[0] - p) * l[0] + (s[1] - p) * l[3] + s[2] * (l[1] + l[2]));
        sum += work + power;
        scale += work.abs() + power.abs();
    }
    (sum / scale).abs()
}

#[test]
fn viscosity_and_artificial_stress_heat_what_they_take() {
    // With both on, in tension (so the artificial stress acts) and across materials: the
    // kinetic energy they remove is the heat they add (Σ m v·a + Σ V σ:L + Σ m ė = 0).
    for (rho, c) in [(1000.0, 3000.0), (1.2, 340.0)] {
        let mut st = two_material_patch(rho, c);
        for p in st.p.iter_mut() {
            *p = -*p;
        }
        let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * 1e-3);
        let prm = params(false);
        let (f, k) = (forces(&st, &nl, &prm), kinematics(&st, &nl, &prm));
        let (mut sum, mut scale, mut heat) = (0.0, 0.0, 0.0);
        for i in 0..st.owned {
            let m = st.mass[i];
            let work = m * (st.v[i][0] * f[i].acc[0] + st.v[i][1] * f[i].acc[1]);
            let (s, p, l) = (st.s[i], st.p[i], k[i].grad_v);
            let power =
                m / st.rho[i] * ((s[0] - p) * l[0] + (s[1] - p) * l[3] + s[2] * (l[1] + l[2]));
            sum += work + power + m * f[i].de_visc;
            scale += work.abs() + power.abs();
            heat += (m * f[i].de_visc).abs();
        }
        assert!(
            heat > 1e-3 * scale,
            "the dissipative terms act: {heat} vs {scale}"
        );
        assert!(
            (sum / scale).abs() < 1e-12,
            "ρ {rho}: residual {}",
            sum / scale
        );
    }
}

/// A patch whose right half is another material of density `rho` and sound speed `c`,
/// with uneven velocities and stresses.
fn two_material_patch(rho: f64, c: f64) -> State {
    let (n, dx) = (10, 1e-3);
    let mut st = patch(n, dx, |x| {
        [
            (x[0] * 700.0).sin() + 0.2,
            (x[1] * 900.0 + x[0] * 300.0).cos(),
        ]
    });
    for i in 0..st.len() {
        let x = [st.x[i][0] / dx, st.x[i][1] / dx];
        st.p[i] = 1e6 * (1.0 + 0.3 * (x[0] * 0.7).sin());
        st.s[i] = [
            2e5 * (x[1] * 0.5).cos(),
            -1e5,
            3e5 * (x[0] * 0.9).sin(),
            1e5,
        ];
        st.c[i] = 3000.0;
        if x[0] >= n as f64 / 2.0 {
            st.material[i] = 1;
            st.rho[i] = rho;
            st.mass[i] = rho * dx * dx;
            st.c[i] = c;
        }
    }
    st
}

#[test]
fn pair_work_is_the_stress_power_across_materials() {
    // Within one material and across impedance ratios of 1, ~3 and ~10⁵ (rock beside
    // air) the momentum and kinematics sums are exact partners: no energy is made.
    for (rho, c) in [(1000.0, 3000.0), (2700.0, 5000.0), (1.2, 340.0)] {
        let r = energy_identity_residual(&two_material_patch(rho, c));
        assert!(r < 1e-12, "ρ {rho}, c {c}: residual {r}");
    }
}

#[test]
fn interface_weights_follow_the_stiffer_side_for_velocity() {
    // Equal impedances: an ordinary pair; rock (Z ≈ 1.35e7) beside air (Z ≈ 408).
    assert_eq!(interface_share(5.0, 5.0), 0.5);
    let air_seen_by_rock = interface_share(2700.0 * 5000.0, 1.2 * 340.0);
    assert!(air_seen_by_rock < 4e-5 && air_seen_by_rock > 0.0);
    assert!(
        (interface_share(1.2 * 340.0, 2700.0 * 5000.0) - (1.0 - air_seen_by_rock)).abs() < 1e-15
    );
    assert_eq!(interface_share(0.0, 0.0), 0.5);
}

/// The forces pass's ∇·v of a density-following fluid is the trace of the kinematics'
/// plain velocity gradient of the same velocities (one material), so the step limit sees the
/// divergence the h update uses; with no fluid marked it stays zero.
#[test]
fn fluid_divergence_of_the_forces_pass_is_the_kinematics_trace() {
    let (n, dx) = (15, 1e-3);
    let st = patch(n, dx, |x| [2.0 * x[0] + 3.0 * x[1], -x[0] + 0.5 * x[1]]);
    let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * dx);
    let fluid = PairParams {
        fluid_materials: 1,
        ..params(false)
    };
    let (f, k) = (forces(&st, &nl, &fluid), kinematics(&st, &nl, &fluid));
    for i in 0..st.owned {
        let trace = k[i].grad_v[0] + k[i].grad_v[3];
        assert!(
            (f[i].div_v - trace).abs() <= 1e-12 * trace.abs().max(1.0),
            "particle {i}: {} against {trace}",
            f[i].div_v
        );
    }
    // Inside, the lattice's normalisation error only (about 1 %): ∇·v = 2.5.
    let centre = 7 * n + 7;
    assert!((f[centre].div_v - 2.5).abs() < 0.05, "{}", f[centre].div_v);
    let solid = forces(&st, &nl, &params(false));
    assert!(solid.iter().all(|o| o.div_v == 0.0));
}

/// Multi-rate stepping sums the forces and gradients of the particles that step only: few
/// marked (the one-by-one gather) or many (the pass skipping unmarked pairs), the marked get
/// the bits of the full pass and the others zeros.
#[test]
fn sums_of_marked_particles_keep_the_bits_of_the_full_pass() {
    let mut st = two_material_patch(1.2, 340.0);
    for p in st.p.iter_mut() {
        *p = -*p;
    }
    let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * 1e-3);
    let prm = params(true);
    let dt = 1e-7;
    let full_f = forces(&st, &nl, &prm);
    let full_k = kinematics_shifted(&st, &nl, &prm, 0.5 * dt);
    let f_bits = |f: &ForcesOut| [f.acc[0], f.acc[1], f.de_visc, f.div_v].map(f64::to_bits);
    let k_bits = |k: &KinematicsOut| {
        let mut b = k.grad_v.to_vec();
        b.extend(k.rate_grad_v);
        b.into_iter().map(f64::to_bits).collect::<Vec<_>>()
    };
    for every in [3, 5, 2] {
        // Every third particle and a third in runs of five (the gather, by runs of one and of
        // several consecutive positions), and every other but a quarter (the pass).
        let mask: Vec<bool> = (0..st.owned)
            .map(|i| match every {
                3 => i % 3 == 0,
                5 => i % 15 < 5,
                _ => i % 4 != 0,
            })
            .collect();
        let runs = (1..st.owned)
            .filter(|&i| mask[i] && mask[i - 1] && nl.position[i] == nl.position[i - 1] + 1)
            .count();
        if every != 2 {
            assert_eq!(
                runs > 0,
                every == 5,
                "runs of consecutive positions: {runs}"
            );
        }
        let f = forces_of(&st, &nl, &prm, Some(&mask));
        let k = kinematics_at_level(&st, &nl, &prm, 0, dt, &mask);
        for i in 0..st.owned {
            if mask[i] {
                assert_eq!(f_bits(&f[i]), f_bits(&full_f[i]), "forces of {i}");
                assert_eq!(k_bits(&k[i]), k_bits(&full_k[i]), "gradient of {i}");
            } else {
                assert_eq!(f[i].acc, [0.0; 2]);
                assert_eq!(k[i].grad_v, [0.0; 4]);
            }
        }
    }
}

/// A coarse particle's gradient over its step reads a finer partner by its mean velocity
/// over the step: its displacement since the step's start over dt, at the mid position.
#[test]
fn a_coarse_step_reads_finer_partners_by_their_displacement() {
    let (n, dx) = (15, 1e-3);
    let dt = 1e-6;
    // The velocity field of the end of the step; the step's mean one is twice it.
    let mut st = patch(n, dx, |x| [2.0 * x[0] + 3.0 * x[1], -x[0] + 0.5 * x[1]]);
    for i in 0..st.owned {
        let mean = st.v[i].map(|v| 2.0 * v);
        st.x_start[i][0] = [st.x[i][0] - dt * mean[0], st.x[i][1] - dt * mean[1]];
    }
    let nl = NeighbourList::build(&st.x, &st.id, st.owned, 2.0 * 1.3 * dx);
    let centre = 7 * n + 7;
    let mut readers = vec![false; st.owned];
    readers[centre] = true;
    // The reader itself moved with one velocity over its step: the mean.
    st.level[centre] = 1;
    st.v[centre] = st.v[centre].map(|v| 2.0 * v);
    let k = kinematics_at_level(&st, &nl, &params(true), 1, dt, &readers);
    // The partners (level 0) enter with twice their velocity: the mean gradient is twice
    // the field's, exact with the correction for a linear field, to O(dt |∇v|) ≈ 4e-6 here
    // (the field is given at the end positions, the sum taken at the mid ones).
    let want = [4.0, 6.0, -2.0, 1.0];
    for (a, b) in k[centre].rate_grad_v.iter().zip(want) {
        assert!((a - b).abs() < 2e-5, "{:?}", k[centre].rate_grad_v);
    }
}
