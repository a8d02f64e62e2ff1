//! The Reactive Controller Framework (in progress).
