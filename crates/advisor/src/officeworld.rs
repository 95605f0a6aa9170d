//! OfficeWorld's feature map. The map is known, so most objects are static facts:
//! `mail(mail)`, `office(office)`, `room(a)` … `room(d)`. Per step, from the
//! position-and-flags observation: `coffee(X)` for the *nearest* coffee (`coffee1`,
//! `coffee2`, ... in map order; ties go to the first), `hasCoffee`, `hasMail`, `visited(X)` for
//! the rooms flagged, and for each move D in `up | right | down | left`: `towards(X,D)` when
//! moving D shortens the shortest path to X, and `decoration(D)` when moving D enters a
//! decoration (the paper's hittingDecoration, per direction).
//!
//! Two choices, both so that the advice leads somewhere: shortest paths respect walls *and*
//! avoid decorations (entering one ends the episode; distances precomputed once per map), and
//! only the nearest coffee is a `coffee(X)`: with both coffees named, the policy's
//! `goto(X) :- coffee(X), not hasCoffee.` would point two ways at once.

use srdqn_asp::{PredId, Reasoner, Sym};
use srdqn_env::EnvSpec;
use srdqn_env::officeworld::{ACTION_NAMES, CELLS, OfficeMap, Pos, WIDTH, blocked, index};

use crate::{AdvisorError, Facts, FeatureMap};

const INPUTS: &[(&str, usize)] = &[
    ("coffee", 1),
    ("hasCoffee", 0),
    ("hasMail", 0),
    ("visited", 1),
    ("towards", 2),
    ("decoration", 1),
];

const ROOMS: [&str; 4] = ["a", "b", "c", "d"];

/// The OfficeWorld feature map (see the module documentation).
#[derive(Clone)]
pub struct OfficeFeatures {
    map: OfficeMap,
    /// Target names and their distance tables: coffees, mail, office, rooms A–D.
    names: Vec<String>,
    distances: Vec<[u16; CELLS]>,
    syms: Vec<Sym>,
    rooms: [Sym; 4],
    moves: [Sym; 4],
    decoration_cells: [bool; CELLS],
    preds: [Option<PredId>; 6],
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
        OfficeFeatures {
            map: map.clone(),
            distances: targets
                .iter()
                .map(|(_, p)| map.safe_distances_to(*p))
                .collect(),
            names: targets.into_iter().map(|(n, _)| n).collect(),
            syms: Vec::new(),
            rooms: [Sym::default(); 4],
            moves: [Sym::default(); 4],
            decoration_cells,
            preds: [None; 6],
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
        for (k, m) in ACTION_NAMES.iter().enumerate() {
            self.moves[k] = r.constant(m);
        }
        Ok(())
    }

    fn reset(&mut self) {}

    fn write(&mut self, obs: &[u8], facts: &mut Facts) {
        let at = obs[..CELLS].iter().position(|&v| v != 0).unwrap_or(0);
        let pos = (at % WIDTH, at / WIDTH);
        let flags = &obs[CELLS..CELLS + 6];
        let [coffee, has_coffee, has_mail, visited, towards, decoration] = self.preds;
        let mut fact = |pred: Option<PredId>, args: &[Sym]| facts.add(pred, args);
        // The nearest coffee (targets 0..n_coffees are the coffees, in map order).
        let n_coffees = self.map.coffees.len();
        if let Some(nearest) = (0..n_coffees).min_by_key(|&k| (self.distances[k][at], k)) {
            fact(coffee, &[self.syms[nearest]]);
        }
        if flags[0] != 0 {
            fact(has_coffee, &[]);
        }
        if flags[1] != 0 {
            fact(has_mail, &[]);
        }
        for k in 0..4 {
            if flags[2 + k] != 0 {
                fact(visited, &[self.rooms[k]]);
            }
        }
        for d in 0..4 {
            if blocked(pos, d) {
                continue;
            }
            let (dx, dy) = srdqn_env::officeworld::ACTION_VEC[d];
            let next = index(((pos.0 as i32 + dx) as usize, (pos.1 as i32 + dy) as usize));
            if self.decoration_cells[next] {
                fact(decoration, &[self.moves[d]]);
            }
            for (t, dist) in self.distances.iter().enumerate() {
                if dist[next] < dist[at] {
                    fact(towards, &[self.syms[t], self.moves[d]]);
                }
            }
        }
    }
}
