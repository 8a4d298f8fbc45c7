//! The fault and misuse suite (fmi2-export/tests/common/misuse.rs) on the amb FMU's C ABI:
//! seeded random call sequences (MISUSE_CASES, MISUSE_SEED for a longer run) and many
//! instances stepped in many threads.

#[path = "../../fmi2-export/tests/common/misuse.rs"]
mod misuse;

fn library() -> std::path::PathBuf {
    misuse::library("AMB_FMU_SO", "libfmu_amb.so")
}

#[test]
fn random_misuse_never_crashes_hangs_or_fails_silently() {
    misuse::run_in_child("random_misuse_never_crashes_hangs_or_fails_silently", "amb", &library(), None);
}

#[test]
fn instances_in_eight_threads_step_as_they_do_in_one() {
    misuse::threads_equal_sequential(&library(), None, 8, 50, 20);
}

/// Regression (found by a 100000-case run, seeds 35988 and 66046): a deserialized state with
/// a huge finite force made the next step overflow; the layer put the instance into the Error
/// state, where fmi2GetReal is legal, and returned Fz = NaN with fmi2OK. A non-finite value is
/// now refused by every get.
#[test]
fn replayed_cases_that_returned_nan_with_ok() {
    misuse::replay(&library(), None, 35988);
    misuse::replay(&library(), None, 66046);
}
