//! Times per-query reasoning for the DoorKey policy + action map over recorded fact sets, for
//! `bench/asp_vs_clingo.sh` (which times clingo on the same fact sets).
//!
//! Usage: `doorkey_queries FACTS_FILE [ROUNDS]` where FACTS_FILE is in the format of
//! `tests/data/doorkey_facts.txt`. Prints one line: `median_ns_per_query=N queries=M`.

use std::time::Instant;

#[path = "../benches/doorkey.rs"]
mod doorkey;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .ok_or("usage: doorkey_queries FACTS_FILE [ROUNDS]")?;
    let rounds: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(50);
    let text = std::fs::read_to_string(path)?;
    let (mut r, sets) = doorkey::setup(&text)?;
    let mut per_round = Vec::with_capacity(rounds);
    let mut actions = 0usize;
    for _ in 0..rounds {
        let t = Instant::now();
        for s in &sets {
            actions += doorkey::query(&mut r, s);
        }
        per_round.push(t.elapsed().as_nanos() as f64 / sets.len() as f64);
    }
    per_round.sort_by(|a, b| a.total_cmp(b));
    println!(
        "median_ns_per_query={:.1} queries={} actions={actions}",
        per_round[rounds / 2],
        sets.len()
    );
    Ok(())
}
