//! Per-query latency of the DoorKey policy + action map (10–20 input facts per query).
//!
//! `cargo bench -p srdqn-asp --bench query`

mod doorkey;

use divan::Bencher;

fn main() {
    divan::main();
}

fn fixture() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/doorkey_facts.txt"
    ))
    .expect("fixture")
}

/// One query, cycling through the 300 recorded fact sets.
#[divan::bench(sample_count = 2000, sample_size = 50)]
fn doorkey_query(b: Bencher) {
    let (mut r, sets) = doorkey::setup(&fixture()).expect("setup");
    let mut i = 0;
    b.bench_local(|| {
        i = (i + 1) % sets.len();
        doorkey::query(&mut r, divan::black_box(&sets[i]))
    });
}

/// Parsing and compiling the rules (done once per run, for scale).
#[divan::bench]
fn doorkey_compile() -> usize {
    let (r, _) = doorkey::setup("").expect("setup");
    r.predicates().count()
}
