//! A query allocates nothing in steady state: counted by a global allocator (this test binary
//! only).

use srdqn_asp::{Outcome, Program, Reasoner};

#[global_allocator]
static GLOBAL: srdqn_testkit::CountingAllocator = srdqn_testkit::CountingAllocator;

const INPUTS: &[(&str, usize)] = include!("data/doorkey_inputs.rs.in");

#[test]
fn steady_state_queries_do_not_allocate() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../rules/doorkey/");
    // A recursive rule and arithmetic too, so that semi-naive rounds and interning are covered.
    let extra = "dist(X,0) :- goal(X).\ndist(X,N+1) :- dist(X,N), N < 3.\n";
    let mut program =
        Program::read_files(&[format!("{root}policy.lp"), format!("{root}action_map.lp")]).unwrap();
    program.add_source("extra.lp", extra).unwrap();
    let mut r = Reasoner::new(&program, INPUTS).unwrap();
    let p = |r: &Reasoner, n: &str, a: usize| r.predicate(n, a).unwrap();
    let (key, door, goal, locked, unlocked, same, carrying, notcarrying, front, left, straight) = (
        p(&r, "key", 1),
        p(&r, "door", 1),
        p(&r, "goal", 1),
        p(&r, "locked", 1),
        p(&r, "unlocked", 0),
        p(&r, "samecolor", 2),
        p(&r, "carrying", 1),
        p(&r, "notcarrying", 0),
        p(&r, "front", 1),
        p(&r, "on_left", 1),
        p(&r, "straight", 1),
    );
    let act = p(&r, "do", 1);
    let [k, d, g] = ["key_yellow", "door_yellow", "goal"].map(|s| r.constant(s));
    let states: [&[(srdqn_asp::PredId, Vec<srdqn_asp::Sym>)]; 3] = [
        &[
            (key, vec![k]),
            (door, vec![d]),
            (same, vec![k, d]),
            (same, vec![d, k]),
            (locked, vec![d]),
            (notcarrying, vec![]),
            (left, vec![k]),
            (straight, vec![d]),
        ],
        &[
            (key, vec![k]),
            (door, vec![d]),
            (same, vec![k, d]),
            (same, vec![d, k]),
            (locked, vec![d]),
            (carrying, vec![k]),
            (front, vec![d]),
        ],
        &[
            (goal, vec![g]),
            (door, vec![d]),
            (unlocked, vec![]),
            (carrying, vec![k]),
            (straight, vec![g]),
        ],
    ];
    let run = |r: &mut Reasoner| {
        let mut actions = 0;
        for s in &states {
            r.clear_inputs();
            for (pred, args) in s.iter() {
                r.add_fact(*pred, args).unwrap();
            }
            assert_eq!(r.solve(), Outcome::Satisfiable);
            actions += r.atoms(act).count();
        }
        actions
    };
    // Warm up: relations and symbols reach their sizes.
    let first = run(&mut r);
    assert_eq!(first, 3);
    let before = srdqn_testkit::allocations();
    for _ in 0..100 {
        assert_eq!(run(&mut r), first);
    }
    assert_eq!(
        srdqn_testkit::allocations() - before,
        0,
        "allocations in 300 steady-state queries"
    );
}
