//! ObjectMemory: the inner observation unchanged, then the last object of each kind seen,
//! against the views of the inner environment played alongside.

use srdqn_env::minigrid::{DOOR, KEY, UNSEEN};
use srdqn_env::object_memory::KINDS;
use srdqn_env::{
    DoorKey, DoorKeyConfig, Environment, FrameStack, ObjectMemory, ObjectMemoryError, OfficeWorld,
    OfficeWorldConfig,
};

const VIEW: usize = 49;

fn doorkey(keys: usize) -> DoorKey {
    DoorKey::new(DoorKeyConfig {
        n_keys: keys,
        ..DoorKeyConfig::default()
    })
    .unwrap()
}

/// The memory a history of views (oldest first) implies: for each kind, the first cell of
/// that kind in the newest view that has one.
fn implied_memory(history: &[Vec<u8>]) -> Vec<u8> {
    let mut memory = Vec::new();
    for &kind in &KINDS {
        let cell = history
            .iter()
            .rev()
            .find_map(|view| view.chunks(3).find(|c| c[0] == kind))
            .unwrap_or(&[UNSEEN, 0, 0]);
        memory.extend_from_slice(cell);
    }
    memory
}

#[test]
fn the_memory_holds_the_last_object_of_each_kind_seen_this_episode() {
    let mut env = ObjectMemory::new(FrameStack::new(doorkey(4), 2).unwrap(), VIEW).unwrap();
    let mut alone = FrameStack::new(doorkey(4), 2).unwrap();
    let inner_len = alone.spec().obs_len();
    assert_eq!(env.spec().obs_shape, [2 * VIEW + KINDS.len(), 3]);
    assert_eq!(env.spec().obs_len(), inner_len + 3 * KINDS.len());
    assert_eq!(&env.spec().highs()[..inner_len], &alone.spec().highs()[..]);
    let mut obs = vec![0u8; env.spec().obs_len()];
    // The caller's buffers are swapped between steps, as the training loop does.
    let mut other = vec![0u8; env.spec().obs_len()];
    let mut inner = vec![0u8; inner_len];
    let (mut forgotten, mut episodes) = (0, 0);
    for seed in 0..20u64 {
        env.reset(Some(seed), &mut obs);
        alone.reset(Some(seed), &mut inner);
        let mut history = vec![inner[..3 * VIEW].to_vec()];
        assert_eq!(&obs[..inner_len], &inner[..]);
        assert_eq!(
            &obs[inner_len..],
            &implied_memory(&history)[..],
            "seed {seed}"
        );
        for t in 0..300usize {
            let action = [2, 2, 0, 2, 1, 2, 3, 2, 0, 0, 4][(t * 7 + seed as usize) % 11];
            let a = env.step(action, &mut other);
            let b = alone.step(action, &mut inner);
            assert_eq!(a, b, "seed {seed}, step {t}");
            history.push(inner[..3 * VIEW].to_vec());
            assert_eq!(&other[..inner_len], &inner[..], "seed {seed}, step {t}");
            assert_eq!(
                &other[inner_len..],
                &implied_memory(&history)[..],
                "seed {seed}, step {t}"
            );
            assert_eq!(env.memory(), &other[inner_len..]);
            // The door remembered while neither view of the stack shows it: what the
            // memory adds to the frames.
            let door = &other[inner_len..][..3];
            if door[0] == DOOR && !other[..inner_len].chunks(3).any(|c| c[0] == DOOR) {
                forgotten += 1;
            }
            std::mem::swap(&mut obs, &mut other);
            if b.done() {
                break;
            }
        }
        episodes += 1;
    }
    assert_eq!(episodes, 20);
    assert!(
        forgotten > 100,
        "the door out of both views but remembered only {forgotten} times"
    );
}

#[test]
fn a_reset_forgets_the_last_episode() {
    let mut env = ObjectMemory::new(doorkey(2), VIEW).unwrap();
    let mut obs = vec![0u8; env.spec().obs_len()];
    let inner_len = 3 * VIEW;
    // Find an episode start whose view shows a key and another whose view shows none.
    let (mut with_key, mut without_key) = (None, None);
    for seed in 0..200u64 {
        env.reset(Some(seed), &mut obs);
        let key_in_view = obs[..inner_len].chunks(3).any(|c| c[0] == KEY);
        match key_in_view {
            true => with_key = with_key.or(Some(seed)),
            false => without_key = without_key.or(Some(seed)),
        }
    }
    let (with_key, without_key) = (with_key.unwrap(), without_key.unwrap());
    env.reset(Some(with_key), &mut obs);
    assert_eq!(obs[inner_len + 3], KEY);
    env.reset(Some(without_key), &mut obs);
    assert_eq!(&obs[inner_len + 3..][..3], &[UNSEEN, 0, 0]);
}

#[test]
fn observations_that_are_not_cells_or_too_short_are_refused() {
    let office = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
    assert!(matches!(
        ObjectMemory::new(office, 1).unwrap_err(),
        ObjectMemoryError::NotCells { .. }
    ));
    for view in [0, VIEW + 1] {
        let err = ObjectMemory::new(doorkey(1), view).unwrap_err();
        assert!(matches!(err, ObjectMemoryError::View { .. }), "{err}");
        assert!(err.to_string().contains("DoorKey-8x8"), "{err}");
    }
}
