//! The fault and misuse suite (fmi2-export/tests/common/misuse.rs) on the rotor FMU's C ABI:
//! seeded random call sequences (MISUSE_CASES, MISUSE_SEED for a longer run) and many
//! instances stepped in many threads, for the disk system the base-motion tests use and for
//! the same disk with the internal contact (event location inside a step).

#[path = "../../fmi2-export/tests/common/misuse.rs"]
mod misuse;

fn library() -> std::path::PathBuf {
    misuse::library("ROTOR_FMU_SO", "libfmu_rotor.so")
}

fn config(name: &str) -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    std::fs::read_to_string(root.join("configs").join(name)).unwrap()
}

#[test]
fn random_misuse_of_the_disk_never_crashes_hangs_or_fails_silently() {
    let text = config("disk.toml");
    misuse::run_in_child("random_misuse_of_the_disk_never_crashes_hangs_or_fails_silently", "rotor (disk)", &library(), Some(&text));
}

#[test]
fn random_misuse_of_the_disk_with_contact_never_crashes_hangs_or_fails_silently() {
    let text = config("disk-contact.toml");
    misuse::run_in_child("random_misuse_of_the_disk_with_contact_never_crashes_hangs_or_fails_silently", "rotor (disk, contact)", &library(), Some(&text));
}

#[test]
fn instances_in_eight_threads_step_as_they_do_in_one() {
    misuse::threads_equal_sequential(&library(), Some(&config("disk.toml")), 8, 50, 20);
}

/// Regression (found by the misuse fuzz, seeds 35 and 296 of a 3000-case run): fmi2DoStep with
/// h = 1.8e308 on the disk, and with h = 1.2e6 on the disk with contact (2^30 contact-check
/// chunks), never returned. Such steps are now refused at once with fmi2Discard and a message,
/// keeping the last good state; a step of a second is still taken.
#[test]
fn a_huge_step_is_discarded_at_once() {
    for (name, h) in [("disk.toml", f64::MAX), ("disk-contact.toml", 1184708.205451494)] {
        let fmu = misuse::Fmu::load(&library(), Some(&config(name)));
        let stepped = misuse::Stepped::new(&fmu, 0);
        assert_eq!(stepped.trace, [0, 0, 0], "{name}: initialized");
        let count = stepped.sink_messages().len();
        let start = std::time::Instant::now();
        assert_eq!(unsafe { (fmu.api.fmi2DoStep)(stepped.c, 0.0, h, 1) }, 2, "{name}: fmi2Discard");
        assert!(start.elapsed() < std::time::Duration::from_secs(1), "{name}: took {:?}", start.elapsed());
        let messages = stepped.sink_messages();
        assert!(messages.len() > count && messages.last().unwrap().2.contains("rad"), "{messages:?}");
        let mut time = f64::NAN;
        assert_eq!(unsafe { (fmu.api.fmi2GetRealStatus)(stepped.c, 2, &mut time) }, 0);
        assert_eq!(time, 0.0, "{name}: the last good state is kept");
        let fresh = misuse::Stepped::new(&fmu, 1);
        assert_eq!(unsafe { (fmu.api.fmi2DoStep)(fresh.c, 0.0, 1.0, 1) }, 0, "{name}: {:?}", fresh.sink_messages());
    }
}

/// Regression (found by a 100000-case run, seed 2940): on the disk, a step of h = 1 s during a
/// speed ramp built a run-up table for that h and took longer than the 20 s hang limit. Such a
/// step is now refused at once with fmi2Discard; a 10 ms ramp step is still taken.
#[test]
fn a_long_step_during_a_speed_ramp_is_discarded_at_once() {
    misuse::replay(&library(), Some(&config("disk.toml")), 2940);
    let fmu = misuse::Fmu::load(&library(), Some(&config("disk.toml")));
    let omega = fmu.vars.iter().find(|v| v.name == "Omega").unwrap().vr;
    for (h, expected) in [(1.0, 2), (0.01, 0)] {
        let stepped = misuse::Stepped::new(&fmu, 0);
        unsafe {
            assert_eq!((fmu.api.fmi2SetReal)(stepped.c, &omega, 1, &100.0), 0);
            assert_eq!((fmu.api.fmi2DoStep)(stepped.c, 0.0, h, 1), 0, "a fixed speed");
            assert_eq!((fmu.api.fmi2SetReal)(stepped.c, &omega, 1, &101.0), 0);
            let start = std::time::Instant::now();
            assert_eq!((fmu.api.fmi2DoStep)(stepped.c, h, h, 1), expected, "h = {h} during a ramp: {:?}", stepped.sink_messages());
            assert!(start.elapsed() < std::time::Duration::from_secs(2), "h = {h}: {:?}", start.elapsed());
        }
    }
}
