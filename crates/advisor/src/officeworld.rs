//! OfficeWorld's feature map. The map is known, so most objects are static facts:
//! `mail(mail)`, `office(office)`, `room(a)` … `room(d)`. Per step, from the
//! position-and-flags observation: `coffee(X)` for the *nearest* coffee (`coffee1`,
//! `coffee2`, ... in map order; ties go to the first), `hasCoffee`, `hasMail`, `visited(X)` for
//! the rooms flagged, `visited(none)` when no room is flagged, and for each move D in
//! `up | right | down | left`: `towards(X,D)` when moving D shortens the shortest path to X,
//! and `decoration(D)` when moving D enters a decoration.
//!
//! `visited(X)` are the observation's room flags: the environment's record of the rooms
//! visited so far in the episode (for a patrol task, its rooms count only in order; see
//! `srdqn_env::officeworld`). They are part of the observation, so no episode memory is needed
//! and the signature (position and flags) still determines every fact.
//!
//! The paper's `hittingDecoration` ("a decoration in the agent's moving direction") has no
//! move argument, and OfficeWorld's agent has no heading: its moving direction is the move it
//! makes next. So `hittingDecoration` is a *per-action atom* (see [`FeatureMap`]'s
//! "Per-action atoms"): for candidate move D it holds exactly when moving D enters a
//! decoration (the cell beyond a wall is never entered, so a blocked move never hits one), and
//! the advisor evaluates rules that read it once per move. It is a function of the position
//! alone: `hittingDecoration` for D ⇔ `decoration(D)`.
//!
//! Two choices, both so that the advice leads somewhere: shortest paths respect walls *and*
//! avoid decorations (entering one ends the episode; distances precomputed once per map), and
//! only the nearest coffee is a `coffee(X)`: with both coffees named, the policy's
//! `goto(X) :- coffee(X), not hasCoffee.` would point two ways at once.

use srdqn_asp::{PredId, Reasoner, Sym};
use srdqn_env::EnvSpec;
use srdqn_env::officeworld::{ACTION_NAMES, CELLS, OfficeMap, Pos, WIDTH, blocked, index};

use crate::{AdvisorError, Facts, FeatureMap, Signature};

const INPUTS: &[(&str, usize)] = &[
    ("coffee", 1),
    ("hasCoffee", 0),
    ("hasMail", 0),
    ("visited", 1),
    ("towards", 2),
    ("decoration", 1),
    ("hittingDecoration", 0),
];

const ROOMS: [&str; 4] = ["a", "b", "c", "d"];

/// The OfficeWorld feature map (see the module documentation).
#[derive(Clone)]
pub struct OfficeFeatures {
    /// Target names: coffees, mail, office, rooms A–D.
    names: Vec<String>,
    syms: Vec<Sym>,
    rooms: [Sym; 4],
    /// `none`, for `visited(none)`.
    none: Sym,
    moves: [Sym; 4],
    /// Per cell, what `write` needs, precomputed from the distances (see [`CellFacts`]).
    cells: Vec<CellFacts>,
    preds: [Option<PredId>; 7],
    /// The cell of the state whose facts were written last (for `per_action_holds`).
    last_cell: usize,
}

/// The position-dependent facts of one cell, precomputed once per map.
#[derive(Clone, Copy, Default)]
struct CellFacts {
    /// The nearest coffee (its target index), if a coffee is reachable.
    nearest_coffee: Option<u8>,
    /// Per move direction: whether it enters a decoration.
    decoration: [bool; 4],
    /// Per move direction: the targets it gets closer to, as a bit set over target indices
    /// (empty for a blocked move; targets past the 64th are left out, see `check`).
    towards: [u64; 4],
}

impl OfficeFeatures {
    /// A feature map for `map` (the environment's [`srdqn_env::OfficeWorld::map`]).
    pub fn new(map: &OfficeMap) -> Self {
        let mut targets: Vec<(String, Pos)> = map
            .coffees
            .iter()
            .enumerate()
            .map(|(k, &p)| (format!("coffee{}", k + 1), p))
            .collect();
        targets.push(("mail".into(), map.mail));
        targets.push(("office".into(), map.office));
        for (r, &p) in map.rooms.iter().enumerate() {
            targets.push((ROOMS[r].into(), p));
        }
        let mut decoration_cells = [false; CELLS];
        for &d in &map.decorations {
            decoration_cells[index(d)] = true;
        }
        let distances: Vec<[u16; CELLS]> = targets
            .iter()
            .map(|(_, p)| map.safe_distances_to(*p))
            .collect();
        let cells = (0..CELLS)
            .map(|at| {
                let pos = (at % WIDTH, at / WIDTH);
                let mut cell = CellFacts {
                    // The nearest coffee (targets 0..n are the coffees, in map order); ties go
                    // to the first.
                    nearest_coffee: (0..map.coffees.len())
                        .min_by_key(|&k| (distances[k][at], k))
                        .map(|k| k as u8),
                    ..CellFacts::default()
                };
                for d in 0..4 {
                    if blocked(pos, d) {
                        continue;
                    }
                    let (dx, dy) = srdqn_env::officeworld::ACTION_VEC[d];
                    let next = index(((pos.0 as i32 + dx) as usize, (pos.1 as i32 + dy) as usize));
                    cell.decoration[d] = decoration_cells[next];
                    for (t, dist) in distances.iter().enumerate().take(64) {
                        if dist[next] < dist[at] {
                            cell.towards[d] |= 1 << t;
                        }
                    }
                }
                cell
            })
            .collect();
        OfficeFeatures {
            names: targets.into_iter().map(|(n, _)| n).collect(),
            syms: Vec::new(),
            rooms: [Sym::default(); 4],
            none: Sym::default(),
            moves: [Sym::default(); 4],
            cells,
            preds: [None; 7],
            last_cell: 0,
        }
    }
}

impl FeatureMap for OfficeFeatures {
    fn inputs(&self) -> &'static [(&'static str, usize)] {
        INPUTS
    }

    fn static_facts(&self) -> String {
        let mut s = String::from("mail(mail).\noffice(office).\n");
        for r in ROOMS {
            s.push_str(&format!("room({r}).\n"));
        }
        s
    }

    fn check(&self, spec: &EnvSpec) -> Result<(), AdvisorError> {
        if spec.obs_shape != [CELLS + 6] {
            return Err(AdvisorError::Config(format!(
                "the OfficeWorld advisor reads the position-and-flags observation ({} bytes); \
                 {} observes {:?} (set the observation to `flags`)",
                CELLS + 6,
                spec.name,
                spec.obs_shape
            )));
        }
        if self.names.len() > 64 {
            return Err(AdvisorError::Config(format!(
                "the OfficeWorld advisor names at most 64 targets; this map has {} \
                 (coffees, mail, office and 4 rooms)",
                self.names.len()
            )));
        }
        Ok(())
    }

    fn bind(&mut self, r: &mut Reasoner) -> Result<(), AdvisorError> {
        for (k, (name, arity)) in INPUTS.iter().enumerate() {
            self.preds[k] = r.predicate(name, *arity);
        }
        self.syms = self.names.iter().map(|n| r.constant(n)).collect();
        for (k, room) in ROOMS.iter().enumerate() {
            self.rooms[k] = r.constant(room);
        }
        self.none = r.constant("none");
        for (k, m) in ACTION_NAMES.iter().enumerate() {
            self.moves[k] = r.constant(m);
        }
        Ok(())
    }

    fn reset(&mut self) {}

    fn max_facts_words(&self) -> usize {
        // coffee/1, hasCoffee, hasMail, visited/1 ×4 (or visited(none) alone), then per move decoration/1 and
        // towards/2 for every target.
        2 + 1 + 1 + 4 * 2 + 4 * (2 + 3 * self.names.len())
    }

    fn max_signature_words(&self) -> usize {
        1
    }

    /// The facts are a function of the position and the six flags alone (no episode memory).
    fn signature(&mut self, obs: &[u8], key: &mut Signature) -> bool {
        let at = obs[..CELLS].iter().position(|&v| v != 0).unwrap_or(0);
        let flags = obs[CELLS..CELLS + 6]
            .iter()
            .enumerate()
            .fold(0u32, |bits, (k, &f)| bits | ((f != 0) as u32) << k);
        key.push(at as u32 | flags << 8);
        true
    }

    fn write(&mut self, obs: &[u8], facts: &mut Facts) {
        let at = obs[..CELLS].iter().position(|&v| v != 0).unwrap_or(0);
        self.last_cell = at;
        let cell = &self.cells[at];
        let flags = &obs[CELLS..CELLS + 6];
        let [
            coffee,
            has_coffee,
            has_mail,
            visited,
            towards,
            decoration,
            _,
        ] = self.preds;
        if let Some(nearest) = cell.nearest_coffee {
            facts.add(coffee, &[self.syms[nearest as usize]]);
        }
        if flags[0] != 0 {
            facts.add(has_coffee, &[]);
        }
        if flags[1] != 0 {
            facts.add(has_mail, &[]);
        }
        for k in 0..4 {
            if flags[2 + k] != 0 {
                facts.add(visited, &[self.rooms[k]]);
            }
        }
        if flags[2..6].iter().all(|&f| f == 0) {
            facts.add(visited, &[self.none]);
        }
        for d in 0..4 {
            if cell.decoration[d] {
                facts.add(decoration, &[self.moves[d]]);
            }
            let mut targets = cell.towards[d];
            while targets != 0 {
                let t = targets.trailing_zeros() as usize;
                targets &= targets - 1;
                facts.add(towards, &[self.syms[t], self.moves[d]]);
            }
        }
    }

    fn per_action_atom(&self) -> Option<&'static str> {
        Some("hittingDecoration")
    }

    /// Moving `action` enters a decoration, from the cell written last.
    fn per_action_holds(&self, action: usize) -> bool {
        self.cells[self.last_cell]
            .decoration
            .get(action)
            .copied()
            .unwrap_or(false)
    }
}
