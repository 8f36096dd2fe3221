//! The inner loop allocates nothing: a counting global allocator sees no allocation over
//! thousands of plant steps (the fixed-size chain kernel, the general path and a batch of four
//! runs) and law evaluations (the model-free proposed law and the model-based SFSSMC), once
//! built.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use control::{AnalyticBatch, AnalyticPlant, LawSpec, Plant, Reference};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread's watch (the test runs alone in its binary).
fn allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    f();
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

#[test]
fn plant_steps_and_laws_allocate_nothing() {
    let model = dynamics::sample::crs_a465().unwrap();
    let reference = Reference {
        q: vec![0.1, 0.3, 0.6],
        dq: vec![0.2, -0.1, 0.3],
        ddq: vec![0.5, 0.4, -0.2],
    };
    let mut plants = [
        AnalyticPlant::new(model.clone(), 25e-6).unwrap(),
        AnalyticPlant::new_chain_kernel(model.clone(), 25e-6).unwrap(),
        AnalyticPlant::new_general(model.clone(), 25e-6).unwrap(),
    ];
    assert!(plants[0].uses_closed_form() && plants[1].uses_chain_kernel());
    assert!(!plants[2].uses_chain_kernel() && !plants[2].uses_closed_form());
    let mut laws: Vec<_> = ["proposed", "sfssmc"]
        .iter()
        .map(|name| {
            LawSpec::default_for(name)
                .unwrap()
                .check(3)
                .unwrap()
                .build(&model)
                .unwrap()
        })
        .collect();
    for plant in &mut plants {
        plant.set_state(0.0, &[0.1, 0.3, 0.6], &[0.0; 3]).unwrap();
    }
    let mut tau = [0.0; 3];
    // Warm up once (nothing is lazily allocated later either; this only keeps the count honest).
    for law in &mut laws {
        law.compute(0.0, plants[0].q(), plants[0].dq(), &reference, &mut tau)
            .unwrap();
    }
    let count = allocations(|| {
        for k in 0..2_000 {
            let t = k as f64 * 50e-6;
            for (p, plant) in plants.iter_mut().enumerate() {
                let law = &mut laws[p % 2];
                let (q, dq) = (plant.q().to_owned_array(), plant.dq().to_owned_array());
                law.compute(t, &q, &dq, &reference, &mut tau).unwrap();
                plant.step(&tau, &[0.0; 3], 50e-6).unwrap();
            }
        }
    });
    assert_eq!(count, 0, "allocations in 4 000 control periods");

    // Four runs in one batch: the lanes' torques set, then one batched step per period.
    let mut batch = AnalyticBatch::new(&model, 25e-6, 4).unwrap();
    for lane in 0..4 {
        let offset = 0.01 * lane as f64;
        batch
            .set_state(lane, 0.0, &[0.1 + offset, 0.3, 0.6], &[0.0; 3])
            .unwrap();
    }
    let mut failed = Default::default();
    let count = allocations(|| {
        for k in 0..2_000 {
            let t = k as f64 * 50e-6;
            for lane in 0..4 {
                let law = &mut laws[lane % 2];
                let (q, dq) = (
                    batch.q(lane).to_owned_array(),
                    batch.dq(lane).to_owned_array(),
                );
                law.compute(t, &q, &dq, &reference, &mut tau).unwrap();
                batch.set_torque(lane, &tau, &[0.0; 3]).unwrap();
            }
            batch.step(50e-6, &mut failed);
        }
    });
    assert!(failed.iter().all(Option::is_none));
    assert_eq!(count, 0, "allocations in 2 000 batched periods of 4 runs");
}

/// A copy of a 3-joint state on the stack (so that the test itself allocates nothing).
trait ToArray {
    fn to_owned_array(&self) -> [f64; 3];
}

impl ToArray for [f64] {
    fn to_owned_array(&self) -> [f64; 3] {
        [self[0], self[1], self[2]]
    }
}
