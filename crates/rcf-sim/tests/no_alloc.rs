//! No allocation per step: a counting global allocator around a stretch of steps that exercises
//! every path (noise, delays, disturbances, contacts making and breaking, slipping, joint limits,
//! trunk and shank contacts of a fall).
#![allow(unsafe_code)]

mod common;

use common::*;
use nalgebra::Vector3;
use rcf_sim::{Disturbance, SensorConfig, SimConfig, Start};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        System.realloc(p, l, n)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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
    let before = ALLOCS.load(Ordering::Relaxed);
    let mut max_contacts = 0;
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
    let allocs = ALLOCS.load(Ordering::Relaxed) - before;
    eprintln!("4000 steps (landing, push, yaw torque, saturation into the limits, fall; up to {max_contacts} contacts): {allocs} allocations");
    assert!(max_contacts > 4, "the fall reached the trunk or shanks");
    assert_eq!(allocs, 0);
}
