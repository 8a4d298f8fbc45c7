//! The fault and misuse suite (fmi2-export/tests/common/misuse.rs) on the controller FMU's C
//! ABI: seeded random call sequences (MISUSE_CASES, MISUSE_SEED for a longer run) and many
//! instances stepped in many threads, for the rig PD the C-ABI tests use (sampled at 8192 Hz: a
//! step spans many samples; the default description has no sensors and is refused).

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
fn random_misuse_of_the_sampled_rig_pd_never_crashes_hangs_or_fails_silently() {
    let text = rig_pd();
    misuse::run_in_child("random_misuse_of_the_sampled_rig_pd_never_crashes_hangs_or_fails_silently", "controller (rig PD)", &library(), Some(&text));
}

#[test]
fn instances_in_eight_threads_step_as_they_do_in_one() {
    misuse::threads_equal_sequential(&library(), Some(&rig_pd()), 8, 50, 20);
}

/// Regression (found by the misuse fuzz, seed 45): fmi2DoStep with h = 1e300 on the sampled rig
/// PD took every one of its 8e303 samples and never returned. It is now refused at once with
/// fmi2Discard and a message, keeping the last good state.
#[test]
fn a_step_spanning_too_many_samples_is_discarded_at_once() {
    let fmu = misuse::Fmu::load(&library(), Some(&rig_pd()));
    let stepped = misuse::Stepped::new(&fmu, 0);
    assert_eq!(stepped.trace, [0, 0, 0], "initialized");
    let sink_count = || stepped.sink_messages().len();
    let before = sink_count();
    let start = std::time::Instant::now();
    let status = unsafe { (fmu.api.fmi2DoStep)(stepped.c, 0.0, 1e300, 1) };
    assert!(start.elapsed() < std::time::Duration::from_secs(1), "took {:?}", start.elapsed());
    assert_eq!(status, 2, "fmi2Discard");
    let messages = stepped.sink_messages();
    assert!(messages.len() > before && messages.last().unwrap().2.contains("samples"), "{messages:?}");
    let mut time = f64::NAN;
    assert_eq!(unsafe { (fmu.api.fmi2GetRealStatus)(stepped.c, 2, &mut time) }, 0);
    assert_eq!(time, 0.0, "the last good state is kept");
    // A step of a second (8192 samples) is still taken.
    let mut fresh = misuse::Stepped::new(&fmu, 1);
    assert_eq!(unsafe { (fmu.api.fmi2DoStep)(fresh.c, 0.0, 1.0, 1) }, 0);
    fresh.step(0);
}

/// Regression (found by the misuse fuzz, seed 275): in Initialization Mode the finite input
/// s5.rz = 1.8e308 m made the PD output -inf, and fmi2GetReal returned it with fmi2OK. The get
/// (and fmi2ExitInitializationMode) are now refused with fmi2Error and a message naming the
/// output, until a sane input is set.
#[test]
fn an_output_overflowing_from_a_huge_finite_input_is_refused() {
    let fmu = misuse::Fmu::load(&library(), Some(&rig_pd()));
    let uri = fmu.uri.as_ref().unwrap();
    let api = &fmu.api;
    let vr = |name: &str| fmu.vars.iter().find(|v| v.name == name).unwrap().vr;
    let (input, output) = (vr("s5.rz"), vr("amb_de.i_z"));
    let sink = Box::<misuse::Sink>::default();
    let callbacks = misuse::callbacks_logging_to(&sink);
    unsafe {
        let c = (api.fmi2Instantiate)(c"pd".as_ptr(), 1, fmu.guid.as_ptr(), uri.as_ptr(), &callbacks, 0, 0);
        assert!(!c.is_null());
        assert_eq!((api.fmi2EnterInitializationMode)(c), 0);
        assert_eq!((api.fmi2SetReal)(c, &input, 1, &f64::MAX), 0, "a finite value within the declared range");
        let mut current = 0.0;
        assert_eq!((api.fmi2GetReal)(c, &output, 1, &mut current), 3);
        assert!(sink.messages.lock().unwrap().last().unwrap().2.contains("amb_de.i_z"), "the message names the output");
        assert_eq!((api.fmi2ExitInitializationMode)(c), 3);
        assert_eq!((api.fmi2SetReal)(c, &input, 1, &1e-5), 0);
        assert_eq!((api.fmi2GetReal)(c, &output, 1, &mut current), 0);
        assert!(current.is_finite());
        assert_eq!((api.fmi2ExitInitializationMode)(c), 0);
        (api.fmi2FreeInstance)(c);
    }
}

/// Regression (found by the misuse fuzz, seed 4231 of a 100000-case run): after
/// fmi2SetupExperiment(startTime = 2.9e279) a step of the sampled rig PD never returned (t + k Ts
/// rounds to t). It is now refused at once with fmi2Discard and a message.
#[test]
fn a_step_at_a_time_too_large_to_resolve_the_sample_period_is_discarded() {
    let fmu = misuse::Fmu::load(&library(), Some(&rig_pd()));
    let sink = Box::<misuse::Sink>::default();
    let callbacks = misuse::callbacks_logging_to(&sink);
    let api = &fmu.api;
    let t = 2.852742078043135e279;
    unsafe {
        let c = (api.fmi2Instantiate)(c"pd".as_ptr(), 1, fmu.guid.as_ptr(), fmu.uri.as_ref().unwrap().as_ptr(), &callbacks, 0, 0);
        assert!(!c.is_null());
        assert_eq!((api.fmi2SetupExperiment)(c, 0, 0.0, t, 0, 0.0), 0);
        assert_eq!((api.fmi2EnterInitializationMode)(c), 0);
        assert_eq!((api.fmi2ExitInitializationMode)(c), 0);
        let start = std::time::Instant::now();
        assert_eq!((api.fmi2DoStep)(c, t, 1.0 / 8192.0, 1), 2);
        assert!(start.elapsed() < std::time::Duration::from_secs(1));
        assert!(sink.messages.lock().unwrap().last().unwrap().2.contains("too large"));
        (api.fmi2FreeInstance)(c);
    }
}

/// Regression (found by a 100000-case run, seed 5885): a deserialized state whose sample clock a
/// master had moved 1e308 s away (checksum recomputed) made the next step take every sample in
/// between. Such a step is now refused at once with fmi2Discard.
#[test]
fn a_replayed_case_with_a_crafted_sample_clock() {
    misuse::replay(&library(), Some(&rig_pd()), 5885);
}
