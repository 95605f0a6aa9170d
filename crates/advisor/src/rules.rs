//! The rule files shipped under `rules/` at the repository root, embedded so that the
//! advisor works from any directory. They are plain ASP that clingo also reads.

/// `rules/doorkey/policy.lp`: the paper's DoorKey partial policy (learned on 5x5, one key).
pub const DOORKEY_POLICY: &str = include_str!("../../../rules/doorkey/policy.lp");
/// `rules/doorkey/action_map.lp`: pickup/open/goto to primitive DoorKey actions.
pub const DOORKEY_ACTION_MAP: &str = include_str!("../../../rules/doorkey/action_map.lp");
/// `rules/minigrid/unlock.lp`: MiniGrid's Unlock (the key of the wanted door, then the door),
/// read by `MiniGridFeatures::with_mission`; with DoorKey's action map.
pub const MINIGRID_UNLOCK: &str = include_str!("../../../rules/minigrid/unlock.lp");
/// `rules/minigrid/keycorridor.lp`: MiniGrid's KeyCorridor (the key of a door seen locked,
/// the door, drop the key before the wanted ball, the ball).
pub const MINIGRID_KEYCORRIDOR: &str = include_str!("../../../rules/minigrid/keycorridor.lp");
/// `rules/minigrid/pickup.lp`: MiniGrid's pickup tasks (UnlockPickup, BlockedUnlockPickup,
/// ObstructedMaze): the key of the locked door (from a box if need be, the blocking ball moved
/// away), the door, the key dropped, the target.
pub const MINIGRID_PICKUP: &str = include_str!("../../../rules/minigrid/pickup.lp");
/// `rules/officeworld/deliver_coffee.lp`: the paper's DeliverCoffee policy.
pub const OFFICE_DELIVER_COFFEE: &str =
    include_str!("../../../rules/officeworld/deliver_coffee.lp");
/// `rules/officeworld/visit_ab.lp`: the paper's VisitAB policy.
pub const OFFICE_VISIT_AB: &str = include_str!("../../../rules/officeworld/visit_ab.lp");
/// `rules/officeworld/action_map.lp`: goto to moves, avoiding decorations.
pub const OFFICE_ACTION_MAP: &str = include_str!("../../../rules/officeworld/action_map.lp");

/// The paper's OfficeWorld rules as §5.1 prints them (`rules/officeworld/paper/`; what had to
/// change, and why, is written in each file): DeliverCoffee with `not hittingDecoration` (a
/// per-action atom of the feature map), VisitAB from `visited(none)` / `visited(a)`, and the
/// action map without a decoration test.
pub mod paper {
    /// `rules/officeworld/paper/deliver_coffee.lp`: DeliverCoffee, verbatim.
    pub const OFFICE_DELIVER_COFFEE: &str =
        include_str!("../../../rules/officeworld/paper/deliver_coffee.lp");
    /// `rules/officeworld/paper/visit_ab.lp`: VisitAB, its room names as constants.
    pub const OFFICE_VISIT_AB: &str = include_str!("../../../rules/officeworld/paper/visit_ab.lp");
    /// `rules/officeworld/paper/action_map.lp`: goto to moves, no decoration test.
    pub const OFFICE_ACTION_MAP: &str =
        include_str!("../../../rules/officeworld/paper/action_map.lp");
}
