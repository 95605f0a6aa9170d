//! Shared by the benchmark and the timing example: the DoorKey rules and fact sets as ids.

use srdqn_asp::{PredId, Program, Reasoner, Sym};

/// The per-step input predicates of the DoorKey rules.
pub const INPUTS: &[(&str, usize)] = include!("../tests/data/doorkey_inputs.rs.in");

/// One query's facts, interned, and the action predicate `do/1` to read.
pub struct FactSet {
    /// The facts: predicate and arguments.
    pub facts: Vec<(PredId, Vec<Sym>)>,
    /// The action predicate `do/1`.
    pub action: PredId,
}

/// Compiles the DoorKey rules and interns the fact sets of a fixture file.
pub fn setup(fixture: &str) -> Result<(Reasoner, Vec<FactSet>), Box<dyn std::error::Error>> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../rules/doorkey/");
    let program =
        Program::read_files(&[format!("{root}policy.lp"), format!("{root}action_map.lp")])?;
    let mut r = Reasoner::new(&program, INPUTS)?;
    let mut sets = Vec::new();
    let mut lines = fixture.lines();
    while let Some(l) = lines.next() {
        if !l.starts_with("%%% case") {
            continue;
        }
        let facts_text = lines.next().unwrap_or("");
        let facts = Program::parse_str("facts.lp", facts_text)?;
        let mut set = Vec::new();
        for s in &facts.ast().statements {
            if let srdqn_asp::ast::Statement::Rule(rule) = s
                && let Some(h) = &rule.head
            {
                let pred = r.predicate(&h.name, h.args.len()).ok_or("unknown input")?;
                let args = h.args.iter().map(|t| r.constant(&t.to_string())).collect();
                set.push((pred, args));
            }
        }
        sets.push(FactSet {
            facts: set,
            action: r.predicate("do", 1).ok_or("no do/1")?,
        });
    }
    Ok((r, sets))
}

/// One query: inputs replaced, solved, actions counted.
pub fn query(r: &mut Reasoner, set: &FactSet) -> usize {
    r.clear_inputs();
    for (p, args) in &set.facts {
        let _ = r.add_fact(*p, args);
    }
    r.solve();
    r.atoms(set.action).count()
}
