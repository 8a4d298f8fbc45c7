//! The fault and misuse suite (fmi2-export/tests/common/misuse.rs) on the contact FMU's C ABI:
//! seeded random call sequences (MISUSE_CASES, MISUSE_SEED for a longer run) and many
//! instances stepped in many threads.

#[path = "../../fmi2-export/tests/common/misuse.rs"]
mod misuse;

fn library() -> std::path::PathBuf {
    misuse::library("CONTACT_FMU_SO", "libfmu_contact.so")
}

#[test]
fn random_misuse_never_crashes_hangs_or_fails_silently() {
    misuse::run_in_child("random_misuse_never_crashes_hangs_or_fails_silently", "contact", &library(), None);
}

#[test]
fn instances_in_eight_threads_step_as_they_do_in_one() {
    misuse::threads_equal_sequential(&library(), None, 8, 50, 20);
}

#[test]
fn a_crafted_fmu_state_holding_non_finite_values_is_refused() {
    misuse::crafted_non_finite_state_is_refused(&library(), None);
}

/// Regression (found by a 100000-case run, seed 20105): fmi2GetReal returned Fz = NaN with
/// fmi2OK; a non-finite value is now refused by every get.
#[test]
fn a_replayed_case_that_returned_nan_with_ok() {
    misuse::replay(&library(), None, 20105);
}
