//! The per-step path allocates nothing: `step` and `reset` of every environment, counted by a
//! global allocator (its own test binary, so no other test's allocations are counted).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use srdqn_env::{
    ActionSet, DoorKey, DoorKeyConfig, Environment, Observation, OfficeWorld, OfficeWorldConfig,
};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_while_playing(env: &mut dyn Environment, steps: usize) -> usize {
    let mut obs = vec![0u8; env.spec().obs_len()];
    let n = env.spec().num_actions();
    env.reset(Some(1), &mut obs);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut state = 12345u64;
    for _ in 0..steps {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let action = (state >> 33) as usize % n;
        if env.step(action, &mut obs).done() {
            env.reset(None, &mut obs);
        }
    }
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn step_and_reset_allocate_nothing() {
    let mut envs: Vec<Box<dyn Environment>> = vec![
        Box::new(DoorKey::new(DoorKeyConfig::default()).unwrap()),
        Box::new(
            DoorKey::new(DoorKeyConfig {
                size: 16,
                n_keys: 4,
                actions: ActionSet::Paper,
                observation: Observation::Full,
                max_steps: Some(50),
            })
            .unwrap(),
        ),
        Box::new(OfficeWorld::new(OfficeWorldConfig::default()).unwrap()),
    ];
    for env in &mut envs {
        let name = env.spec().name.clone();
        assert_eq!(allocations_while_playing(env.as_mut(), 20_000), 0, "{name}");
    }
}
