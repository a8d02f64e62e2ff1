//! No allocation per step: a counting global allocator around a stretch of steps that exercises
//! every path (noise, delays, disturbances, contacts making and breaking, slipping, joint limits,
//! trunk and shank contacts of a fall).
#![allow(unsafe_code)]

mod common;

use common::*;
use nalgebra::Vector3;
use rcf_sim::{Disturbance, SensorConfig, SimConfig, Start};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::Ordering;

struct Counting;

thread_local! {
    // Counting and the count are per thread: the harness's other threads (output capture, the
    // other test of this file) allocate whenever they like and must not be counted. `const`
    // initialisation: reading them never allocates nor registers a destructor.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    if COUNTING.try_with(|c| c.get()).unwrap_or(false) {
        ALLOCS.with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note();
        System.alloc(l)
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        note();
        System.alloc_zeroed(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        note();
        System.realloc(p, l, n)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Runs `f` with counting on for this thread only and returns the allocations it made.
fn allocations<R>(f: impl FnOnce() -> R) -> (usize, R) {
    let before = ALLOCS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    let r = f();
    COUNTING.with(|c| c.set(false));
    (ALLOCS.with(Cell::get) - before, r)
}

/// The counter itself: it sees an allocation made in the counted region and nothing outside it,
/// so that the stepping test can neither flake (other threads) nor pass vacuously (a counter
/// that never counts).
#[test]
fn the_allocation_counter_counts_this_thread_only() {
    let (n, v) = allocations(|| std::hint::black_box(vec![1.0f64; 16]));
    assert!(n >= 1, "the counting allocator missed a Vec allocation");
    drop(v);
    let (n, ()) = allocations(|| ());
    assert_eq!(n, 0);
    // Another thread allocating while this one counts: not counted. The thread is started
    // before counting and released by a flag, so that only its allocations fall in the window.
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    let (go, done) = (Arc::new(AtomicBool::new(false)), Arc::new(AtomicBool::new(false)));
    let other = {
        let (go, done) = (go.clone(), done.clone());
        std::thread::spawn(move || {
            while !go.load(Ordering::Acquire) {
                std::hint::spin_loop();
            }
            let v: Vec<Vec<u8>> = (0..100).map(|k| vec![0u8; 64 + k]).collect();
            done.store(true, Ordering::Release);
            v.len()
        })
    };
    let (n, ()) = allocations(|| {
        go.store(true, Ordering::Release);
        while !done.load(Ordering::Acquire) {
            std::hint::spin_loop();
        }
    });
    assert_eq!(other.join().ok(), Some(100));
    assert_eq!(n, 0, "allocations of another thread were counted");
}

#[test]
fn stepping_does_not_allocate() {
    let mut sensors = SensorConfig::typical();
    sensors.encoder_delay = 3;
    sensors.imu_delay = 2;
    let cfg = SimConfig { sensors, ..SimConfig::default() };
    // Dropped from 5 cm: contacts make, bounce and settle.
    let mut w = hyq_world(cfg, 0.05);
    let push = w
        .add_disturbance(Disturbance::force(
            "trunk",
            Vector3::new(0.0, -0.17, 0.0),
            Vector3::new(0.0, 400.0, 0.0),
            Start::OnTrigger,
            0.5,
        ))
        .unwrap();
    w.add_disturbance(Disturbance::torque("trunk", Vector3::new(0.0, 0.0, 200.0), Start::At(0.3), 0.5)).unwrap();
    let ctl = StandController::hyq(w.model(), 400.0, 15.0);
    let mut tau = vec![0.0; 12];
    let zero = vec![0.0; 12];
    let saturating = vec![400.0; 12];
    let mut max_contacts = 0;
    let (allocs, ()) = allocations(|| {
        for k in 0..4000 {
            if k == 1000 {
                w.trigger_disturbance(push).unwrap();
            }
            // Stand, then saturate every joint into its limit, then go limp and fall.
            let cmd: &[f64] = if k < 2000 {
                ctl.torques(w.sensors(), &mut tau);
                &tau
            } else if k < 2500 {
                &saturating
            } else {
                &zero
            };
            w.step(cmd).unwrap();
            max_contacts = max_contacts.max(w.truth().active_contacts);
        }
    });
    eprintln!("4000 steps (landing, push, yaw torque, saturation into the limits, fall; up to {max_contacts} contacts): {allocs} allocations");
    assert!(max_contacts > 4, "the fall reached the trunk or shanks");
    assert_eq!(allocs, 0);
}
