//! Boundary conditions on the domain edges: free (nothing to do), symmetry planes (mirror
//! ghosts), fixed layers (velocity zero) and absorbing edges (Lysmer–Kuhlemeyer dashpots).

use super::state::{flag, State};
use crate::config::{Boundary, BoundaryKind, Side};
use crate::geometry::Point;

/// Bit set in a ghost's id for each plane it was mirrored across (real ids stay below 2^56).
const GHOST_BIT: u32 = 56;

impl Side {
    /// Coordinate index normal to the side and the outward sign.
    pub(crate) fn axis(self) -> (usize, f64) {
        match self {
            Side::Left => (0, -1.0),
            Side::Right => (0, 1.0),
            Side::Bottom => (1, -1.0),
            Side::Top => (1, 1.0),
        }
    }

    fn index(self) -> u32 {
        match self {
            Side::Left => 0,
            Side::Right => 1,
            Side::Bottom => 2,
            Side::Top => 3,
        }
    }
}

/// A mirror ghost: a copy of entry `source` reflected across the plane `axis = plane`.
#[derive(Clone, Copy, Debug)]
pub struct Ghost {
    pub source: usize,
    pub axis: usize,
    pub plane: f64,
}

#[derive(Clone, Debug, Default)]
pub struct Boundaries {
    pub sides: Vec<Boundary>,
}

impl Boundaries {
    pub fn new(sides: &[Boundary]) -> Boundaries {
        Boundaries {
            sides: sides.to_vec(),
        }
    }

    /// Mark fixed and absorbing layers by the particles' positions at the start: a fixed layer
    /// is one kernel support deep, an absorbing layer one particle spacing.
    pub fn mark(&self, st: &mut State, h_over_dx: f64) {
        for b in &self.sides {
            let (axis, sign) = b.side.axis();
            for i in 0..st.owned {
                let depth = sign * (b.position - st.x[i][axis]);
                let dx = st.h[i] / h_over_dx;
                match b.kind {
                    BoundaryKind::Fixed if depth < 2.0 * st.h[i] => st.flags[i] |= flag::FIXED,
                    BoundaryKind::Absorbing if depth < dx => st.flags[i] |= flag::ABSORBING,
                    _ => {}
                }
            }
        }
    }

    /// Append mirror ghosts of the entries within `reach` of each symmetry plane (ghosts of
    /// earlier planes included, which fills the corner of a quarter model).
    pub fn add_ghosts(&self, st: &mut State, reach: f64) -> Vec<Ghost> {
        let mut ghosts = Vec::new();
        for b in self
            .sides
            .iter()
            .filter(|b| b.kind == BoundaryKind::Symmetry)
        {
            let (axis, _) = b.side.axis();
            let n = st.len();
            for i in 0..n {
                if (st.x[i][axis] - b.position).abs() < reach {
                    let g = Ghost {
                        source: i,
                        axis,
                        plane: b.position,
                    };
                    let id = st.id[i] | 1u64 << (GHOST_BIT + b.side.index());
                    let (x, v) = mirror(&g, st.x[i], st.v[i]);
                    st.push_partial(id, x, v, st.mass[i], st.rho[i], st.h[i]);
                    let (m, c) = (st.material[i], st.c[i]);
                    *st.material.last_mut().unwrap() = m;
                    *st.c.last_mut().unwrap() = c;
                    ghosts.push(g);
                }
            }
        }
        ghosts
    }

    /// Move the ghosts with their sources (between rebuilds of the neighbour lists), with the
    /// density and sound speed the kinematics read.
    pub fn refresh_ghost_kinematics(ghosts: &[Ghost], st: &mut State, first: usize) {
        for (k, g) in ghosts.iter().enumerate() {
            let (x, v) = mirror(g, st.x[g.source], st.v[g.source]);
            let to = first + k;
            st.x[to] = x;
            st.v[to] = v;
            st.rho[to] = st.rho[g.source];
            st.h[to] = st.h[g.source];
            st.c[to] = st.c[g.source];
        }
    }

    /// Multi-rate stepping: the sources' step levels and mirrored step-start positions.
    pub fn refresh_ghost_levels(ghosts: &[Ghost], st: &mut State, first: usize) {
        for (k, g) in ghosts.iter().enumerate() {
            let to = first + k;
            st.level[to] = st.level[g.source];
            let starts = st.x_start[g.source].map(|x| mirror(g, x, [0.0; 2]).0);
            st.x_start[to] = starts;
        }
    }

    /// Copy the stress fields to the ghosts (in creation order, so ghosts of ghosts follow).
    pub fn refresh_ghost_stress(ghosts: &[Ghost], st: &mut State, first: usize) {
        for (k, g) in ghosts.iter().enumerate() {
            let (i, to) = (g.source, first + k);
            st.rho[to] = st.rho[i];
            st.h[to] = st.h[i];
            st.p[to] = st.p[i];
            st.c[to] = st.c[i];
            let s = st.s[i];
            st.s[to] = [s[0], s[1], -s[2], s[3]];
            st.failed[to] = st.failed[i];
        }
    }

    /// Dashpot accelerations of the absorbing layer: traction −ρ c_p v_n on the normal and
    /// −ρ c_s v_t on the tangential velocity over the particle's edge length dx, per mass ρ dx².
    pub fn absorb(&self, st: &State, speeds: &[(f64, f64)], i: usize, acc: &mut [f64; 2]) {
        if st.flags[i] & flag::ABSORBING == 0 {
            return;
        }
        let dx = (st.mass[i] / st.rho[i]).sqrt();
        for b in self
            .sides
            .iter()
            .filter(|b| b.kind == BoundaryKind::Absorbing)
        {
            let (axis, sign) = b.side.axis();
            let dx_here = dx.max(f64::MIN_POSITIVE);
            if sign * (b.position - st.x[i][axis]) >= 2.0 * dx_here {
                continue;
            }
            let (cp, cs) = speeds[i];
            acc[axis] -= cp * st.v[i][axis] / dx_here;
            acc[1 - axis] -= cs * st.v[i][1 - axis] / dx_here;
        }
    }

    pub fn is_fixed(st: &State, i: usize) -> bool {
        st.flags[i] & flag::FIXED != 0
    }
}

/// Position and velocity of a ghost.
fn mirror(g: &Ghost, x: Point, v: Point) -> (Point, Point) {
    let mut xm = x;
    let mut vm = v;
    xm[g.axis] = 2.0 * g.plane - x[g.axis];
    vm[g.axis] = -v[g.axis];
    (xm, vm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_model_ghosts_fill_the_corner() {
        let b = Boundaries::new(&[
            Boundary {
                side: Side::Left,
                kind: BoundaryKind::Symmetry,
                position: 0.0,
            },
            Boundary {
                side: Side::Bottom,
                kind: BoundaryKind::Symmetry,
                position: 0.0,
            },
        ]);
        let mut st = State::default();
        st.push_partial(7, [0.1, 0.2], [1.0, 2.0], 1.0, 1.0, 0.1);
        st.owned = 1;
        let ghosts = b.add_ghosts(&mut st, 0.5);
        assert_eq!(ghosts.len(), 3);
        assert_eq!(st.x[1..], [[-0.1, 0.2], [0.1, -0.2], [-0.1, -0.2]]);
        assert_eq!(st.v[3], [-1.0, -2.0]);
        let ids: std::collections::BTreeSet<u64> = st.id.iter().copied().collect();
        assert_eq!(ids.len(), 4);
    }
}
