//! The per-step path allocates nothing: `step` and `reset` of every environment, counted by a
//! global allocator (its own test binary, so no other test's allocations are counted).

use srdqn_env::{
    ActionSet, DoorKey, DoorKeyConfig, Environment, FamilyEnv, FrameStack, Layouts, MiniGridId,
    ObjectMemory, Observation, OfficeWorld, OfficeWorldConfig,
};

#[global_allocator]
static GLOBAL: srdqn_testkit::CountingAllocator = srdqn_testkit::CountingAllocator;

fn allocations_while_playing(env: &mut dyn Environment, steps: usize) -> usize {
    let mut obs = vec![0u8; env.spec().obs_len()];
    let n = env.spec().num_actions();
    env.reset(Some(1), &mut obs);
    let before = srdqn_testkit::allocations();
    let mut state = 12345u64;
    for _ in 0..steps {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let action = (state >> 33) as usize % n;
        if env.step(action, &mut obs).done() {
            // Every other episode reseeds: `reset(Some(_))` must not allocate either.
            let seed = (state >> 40) & 1 == 0;
            env.reset(seed.then_some(state >> 45), &mut obs);
        }
    }
    srdqn_testkit::allocations() - before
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
                layouts: Layouts::Srdqn,
            })
            .unwrap(),
        ),
        // MiniGrid's layouts (NumPy's generator) for one key.
        Box::new(
            DoorKey::new(DoorKeyConfig {
                size: 16,
                ..DoorKeyConfig::default()
            })
            .unwrap(),
        ),
        Box::new(OfficeWorld::new(OfficeWorldConfig::default()).unwrap()),
        Box::new(FrameStack::new(DoorKey::new(DoorKeyConfig::default()).unwrap(), 4).unwrap()),
        Box::new(
            ObjectMemory::new(
                FrameStack::new(DoorKey::new(DoorKeyConfig::default()).unwrap(), 2).unwrap(),
                49,
            )
            .unwrap(),
        ),
    ];
    // The 12 MiniGrid family ids, reset with a seed (a new NumPy generator) and without.
    for id in MiniGridId::ALL {
        envs.push(Box::new(FamilyEnv::new(id)));
    }
    envs.push(Box::new(FamilyEnv::with_actions(
        MiniGridId::ObstructedMaze1Dlhb,
        ActionSet::Paper,
    )));
    envs.push(Box::new(
        FamilyEnv::new(MiniGridId::KeyCorridorS4R3)
            .with_observation(srdqn_env::family::FamilyObservation::ImageAndMission),
    ));
    for env in &mut envs {
        let name = env.spec().name.clone();
        assert_eq!(allocations_while_playing(env.as_mut(), 20_000), 0, "{name}");
    }
}

#[test]
fn labels_allocate_nothing() {
    use srdqn_env::Labelled;
    let mut doorkey = DoorKey::new(DoorKeyConfig {
        n_keys: 3,
        ..DoorKeyConfig::default()
    })
    .unwrap();
    let mut office = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
    let mut obs = vec![0u8; doorkey.spec().obs_len()];
    let mut office_obs = vec![0u8; office.spec().obs_len()];
    doorkey.reset(Some(3), &mut obs);
    office.reset(None, &mut office_obs);
    let before = srdqn_testkit::allocations();
    let mut seen = 0u32;
    for i in 0..5_000usize {
        if doorkey.step(i * 7 % 6, &mut obs).done() {
            doorkey.reset(None, &mut obs);
        }
        if office.step(i * 5 % 4, &mut office_obs).done() {
            office.reset(None, &mut office_obs);
        }
        seen |= doorkey.labels() | office.labels();
    }
    assert_eq!(srdqn_testkit::allocations() - before, 0);
    assert_ne!(seen, 0, "the play passes labelled cells");
}
