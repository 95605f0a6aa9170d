//! Integration tests of srdqn-env, built as one binary.

#[path = "suite/doorkey.rs"]
mod doorkey;
#[path = "suite/frame_stack.rs"]
mod frame_stack;
#[path = "suite/labels.rs"]
mod labels;
#[path = "suite/object_memory.rs"]
mod object_memory;
#[path = "suite/officeworld.rs"]
mod officeworld;
#[path = "suite/traces.rs"]
mod traces;
