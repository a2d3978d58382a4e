//! The per-sampler memory models (issue 12) against the bytes really held.
//!
//! A counting global allocator records the peak of live heap bytes while
//! each sampler runs at a moderate size; the sampler's stated model
//! (`memory_bytes`) must bound that peak from above and not overstate it
//! by more than 3× (a model that says "a lot" tests nothing). Requests
//! whose model exceeds `MAX_ALLOC_BYTES` are refused before allocating,
//! with a message naming the request and the limit. One test function, so
//! no other test allocates while a peak is measured.

use pointillist::pointset::{
    void_and_cluster, void_and_cluster_memory_bytes, Ccvt, GaussianBlueNoise, Lloyd, PoissonDisk,
    PoissonMethod, PoissonRadius, SampleElimination,
};
use pointillist::sampler::{Sampler, MAX_ALLOC_BYTES};
use pointillist::seed::Seed;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            let now = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = System.realloc(ptr, layout, new_size);
        if !p.is_null() {
            // The old and the new block coexist during a moving realloc.
            let now = LIVE.fetch_add(new_size, Ordering::Relaxed) + new_size;
            PEAK.fetch_max(now, Ordering::Relaxed);
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Peak live heap bytes above the level before `f` ran.
fn peak_of(f: impl FnOnce()) -> u128 {
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    f();
    (PEAK.load(Ordering::Relaxed) - base) as u128
}

fn check(name: &str, model: u128, f: impl FnOnce()) {
    let peak = peak_of(f);
    let ratio = model as f64 / peak as f64;
    eprintln!("{name}: model {model} B, measured peak {peak} B, model/peak {ratio:.2}");
    assert!(
        model >= peak,
        "{name}: the model ({model} B) is below the peak ({peak} B)"
    );
    assert!(
        ratio <= 3.0,
        "{name}: the model ({model} B) overstates the peak ({peak} B) by {ratio:.2}×"
    );
}

#[test]
fn memory_models_bound_the_peak_and_refuse_over_the_limit() {
    // Warm rayon's pool so its threads' allocations are not counted.
    let _ = SampleElimination::new(2, 5.0, true, Seed(0))
        .unwrap()
        .sample(100)
        .unwrap();

    for (d, n) in [(2, 100_000), (3, 30_000)] {
        let s = SampleElimination::new(d, 5.0, false, Seed(1)).unwrap();
        check(
            &format!("sample_elimination {d}D n={n}"),
            s.memory_bytes(n),
            || {
                s.sample(n).unwrap();
            },
        );
    }
    let p = PoissonDisk::new(
        2,
        PoissonRadius::Auto,
        PoissonMethod::Bridson,
        30,
        1000,
        true,
        Seed(1),
    )
    .unwrap();
    check(
        "poisson_disk n=100000",
        p.memory_bytes(100_000).unwrap(),
        || {
            p.sample(100_000).unwrap();
        },
    );
    // The parallel method (issue 19): its grids, per-slab lists and the fit.
    for (d, n) in [(2usize, 100_000usize), (3, 30_000)] {
        let p = PoissonDisk::new(
            d,
            PoissonRadius::Auto,
            PoissonMethod::Parallel,
            30,
            1000,
            true,
            Seed(1),
        )
        .unwrap();
        check(
            &format!("poisson_disk parallel {d}D n={n}"),
            p.memory_bytes(n).unwrap(),
            || {
                p.sample(n).unwrap();
            },
        );
    }
    let lloyd = Lloyd::new(2, 0.0, Seed(1)).unwrap();
    check("lloyd n=50000", Lloyd::memory_bytes(50_000), || {
        lloyd.sample(50_000).unwrap();
    });
    let ccvt = Ccvt::new(2, 64, 8, Seed(1)).unwrap();
    check("ccvt n=10000", ccvt.memory_bytes(10_000), || {
        ccvt.sample(10_000).unwrap();
    });
    let gbn = GaussianBlueNoise::new(2, 1.0, 1.0, true, Seed(1)).unwrap();
    check(
        "gaussian_blue_noise n=50000",
        gbn.memory_bytes(50_000),
        || {
            gbn.sample(50_000).unwrap();
        },
    );
    check(
        "void_and_cluster 64",
        void_and_cluster_memory_bytes(64),
        || {
            void_and_cluster(64, 1.5, Seed(1)).unwrap();
        },
    );

    // Over the limit: refused at once, naming the request and the limit.
    let big = SampleElimination::new(8, 100.0, false, Seed(1)).unwrap();
    assert!(big.memory_bytes(600_000) > MAX_ALLOC_BYTES as u128);
    let refused = |e: String, what: &str| {
        assert!(
            e.contains(what) && e.contains("64 GiB") && e.contains("working memory"),
            "{e}"
        );
    };
    let peak = peak_of(|| {
        refused(
            big.sample(600_000).unwrap_err().to_string(),
            "n = 600000 points in 8D",
        );
    });
    assert!(peak < 1 << 20, "{peak} bytes allocated before refusing");
    assert!(Lloyd::memory_bytes(50_000_000) > MAX_ALLOC_BYTES as u128);
    let peak = peak_of(|| {
        refused(
            lloyd.sample(50_000_000).unwrap_err().to_string(),
            "n = 50000000 points",
        );
    });
    assert!(peak < 1 << 20, "{peak} bytes allocated before refusing");
    // Inside the caps, the other models stay under the limit (their caps
    // are what keeps them there): the largest allowed requests.
    assert!(ccvt.memory_bytes((1 << 28) / 64) <= MAX_ALLOC_BYTES as u128);
    assert!(void_and_cluster_memory_bytes(128) < 1 << 20);
    assert!(gbn.memory_bytes((1 << 24) - 1) <= MAX_ALLOC_BYTES as u128);
}
