//! The frame loop of `recruitment::run` allocates nothing per frame on the dual Newton
//! path: a counting global allocator (per thread) compares a trial of N frames with one of
//! 2N frames. Before its loop `run` sizes its results (the same number of vectors for any
//! number of frames; the previous frame's solution, the warm start, is one buffer reused);
//! any allocation in the loop would show as a difference. Every frame must have taken the
//! dual Newton path (the interior-point fallback allocates).
//!
//! Cases: the built-in lower limb (47 muscles, 5 DOF) with the smooth criteria of Tab 3.3
//! (p = 2, p = 3, soft saturation p = 2 and 3), and the OpenSim gait2392 trial (92 muscles,
//! 23 DOF, weak pelvis residuals) with p = 2 where ../shared/data has it.

use myoforce::analysis::recruitment::{self, Shift};
use myoforce::loads::LoadTable;
use myoforce::recruit::{Criterion, RecruitSettings, SolvedBy};
use myoforce::signal::drivers::Drivers;
use myoforce::{Model, Workspace};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

#[path = "../../myoforce-osim/tests/common/trials.rs"]
mod trials;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    // (try_with: the thread-local may be gone while a thread exits)
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(|c| c.get())
}

/// The first `n` frames of `d`.
fn first(d: &Drivers, n: usize) -> Drivers {
    let nc = d.n_coordinates;
    Drivers {
        times: d.times[..n].to_vec(),
        n_coordinates: nc,
        q: d.q[..n * nc].to_vec(),
        qd: d.qd[..n * nc].to_vec(),
        qdd: d.qdd[..n * nc].to_vec(),
    }
}

/// Allocations of `recruitment::run` on the first N and 2N frames, each in a fresh
/// workspace: the difference.
fn extra_allocations(
    model: &Model,
    d: &Drivers,
    l: &LoadTable,
    criterion: Criterion,
    n: usize,
) -> i64 {
    let settings = RecruitSettings {
        criterion,
        ..Default::default()
    };
    let shift = Shift::none(model.muscles.len());
    let mut counts = Vec::new();
    for frames in [n, 2 * n] {
        let short = first(d, frames);
        let mut ws = Workspace::new(model);
        let before = allocations();
        let res = recruitment::run(model, &short, l, &settings, &shift, &mut ws);
        let after = allocations();
        for (f, r) in res.frames.iter().enumerate() {
            assert_eq!(
                r.path,
                Some(SolvedBy::DualNewton),
                "{}: frame {f} ({:?}) did not take the dual Newton path",
                criterion.label(),
                r.status
            );
        }
        counts.push(after - before);
    }
    let extra = counts[1] as i64 - counts[0] as i64;
    println!(
        "{}: {} allocations for {n} frames, {} for {}: {extra} more",
        criterion.label(),
        counts[0],
        counts[1],
        2 * n,
    );
    extra
}

#[test]
fn builtin_frame_loop_allocates_nothing() {
    let (model, d, l) = trials::lower_limb();
    for criterion in [
        Criterion::Polynomial { p: 2.0 },
        Criterion::Polynomial { p: 3.0 },
        Criterion::SoftSaturation { p: 2.0 },
        Criterion::SoftSaturation { p: 3.0 },
    ] {
        assert_eq!(extra_allocations(&model, &d, &l, criterion, 60), 0);
    }
}

#[test]
fn gait2392_frame_loop_allocates_nothing() {
    let Some((model, d, l)) = trials::gait2392() else {
        return;
    };
    assert_eq!(
        extra_allocations(&model, &d, &l, Criterion::Polynomial { p: 2.0 }, 60),
        0
    );
}
