//! Integration tests of srdqn-env, built as one binary.

#[path = "suite/doorkey.rs"]
mod doorkey;
#[path = "suite/family.rs"]
mod family;
#[path = "suite/family_traces.rs"]
mod family_traces;
#[path = "suite/frame_stack.rs"]
mod frame_stack;
#[path = "suite/labels.rs"]
mod labels;
#[path = "suite/minigrid_layouts.rs"]
mod minigrid_layouts;
#[path = "suite/object_memory.rs"]
mod object_memory;
#[path = "suite/officeworld.rs"]
mod officeworld;
#[path = "suite/traces.rs"]
mod traces;
