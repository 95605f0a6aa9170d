//! FrameStack: the last k observations, newest first, against the inner environment played
//! alongside.

use srdqn_env::frame_stack::MAX_FRAMES;
use srdqn_env::{DoorKey, DoorKeyConfig, Environment, FrameStack, FrameStackError};

fn doorkey() -> DoorKey {
    DoorKey::new(DoorKeyConfig {
        n_keys: 2,
        ..DoorKeyConfig::default()
    })
    .unwrap()
}

#[test]
fn a_stack_holds_the_last_observations_newest_first() {
    let k = 3;
    let mut stack = FrameStack::new(doorkey(), k).unwrap();
    let mut alone = doorkey();
    let n = alone.spec().obs_len();
    assert_eq!(stack.spec().obs_shape, [3, 7, 7, 3]);
    assert_eq!(stack.spec().obs_len(), k * n);
    assert_eq!(stack.spec().highs(), alone.spec().highs().repeat(k));
    assert_eq!(stack.spec().action_names, alone.spec().action_names);

    let mut obs = vec![0u8; k * n];
    let mut view = vec![0u8; n];
    // The caller's buffers are swapped between steps, as the training loop does; the stack
    // must not depend on getting its last observation back.
    let mut other = vec![0u8; k * n];
    stack.reset(Some(7), &mut obs);
    alone.reset(Some(7), &mut view);
    // A reset fills every frame with the first view.
    let mut history = vec![view.clone(); k];
    for frame in obs.chunks(n) {
        assert_eq!(frame, &view[..]);
    }
    for t in 0..200 {
        let action = [2, 0, 2, 1, 3, 2, 2, 1][t % 8];
        let a = stack.step(action, &mut other);
        let b = alone.step(action, &mut view);
        assert_eq!(a, b, "step {t}");
        history.insert(0, view.clone());
        history.truncate(k);
        for (i, frame) in other.chunks(n).enumerate() {
            assert_eq!(frame, &history[i][..], "step {t}, frame {i}");
        }
        std::mem::swap(&mut obs, &mut other);
        if b.done() {
            break;
        }
    }
}

#[test]
fn frame_counts_outside_the_range_are_refused() {
    assert_eq!(
        FrameStack::new(doorkey(), 0).unwrap_err(),
        FrameStackError::Frames(0)
    );
    assert!(FrameStack::new(doorkey(), MAX_FRAMES + 1).is_err());
    // One frame is the environment itself, renamed.
    let mut one = FrameStack::new(doorkey(), 1).unwrap();
    let mut alone = doorkey();
    let (mut a, mut b) = (vec![0u8; 147], vec![0u8; 147]);
    one.reset(Some(3), &mut a);
    alone.reset(Some(3), &mut b);
    assert_eq!(a, b);
}
