//! The fault and misuse suite (fmi2-export/tests/common/misuse.rs) on the controller FMU's C
//! ABI: seeded random call sequences (MISUSE_CASES, MISUSE_SEED for a longer run) and many
//! instances stepped in many threads, for the default (continuous) controller and for the rig
//! PD the C-ABI tests use (sampled at 8192 Hz: a step spans many samples).

#[path = "../../fmi2-export/tests/common/misuse.rs"]
mod misuse;

fn library() -> std::path::PathBuf {
    misuse::library("CONTROLLER_FMU_SO", "libfmu_controller.so")
}

fn rig_pd() -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    std::fs::read_to_string(root.join("configs/rig-pd-controller.toml")).unwrap()
}

#[test]
fn random_misuse_never_crashes_hangs_or_fails_silently() {
    misuse::run_in_child("random_misuse_never_crashes_hangs_or_fails_silently", "controller", &library(), None);
}

#[test]
fn random_misuse_of_the_sampled_rig_pd_never_crashes_hangs_or_fails_silently() {
    let text = rig_pd();
    misuse::run_in_child("random_misuse_of_the_sampled_rig_pd_never_crashes_hangs_or_fails_silently", "controller (rig PD)", &library(), Some(&text));
}

#[test]
fn instances_in_eight_threads_step_as_they_do_in_one() {
    misuse::threads_equal_sequential(&library(), None, 8, 50, 20);
    misuse::threads_equal_sequential(&library(), Some(&rig_pd()), 8, 50, 20);
}
