//! `rotorfmu system`: a good description gives an SSP archive whose SystemStructure.ssd lists
//! every component and connection; each wiring mistake is refused with the description file,
//! the connection and the reason named, a non-zero exit code and no archive written.
//!
//! The FMUs here are archives holding only a modelDescription.xml: the export reads nothing
//! else, so the tests need no built FMU.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// One ScalarVariable: name, causality, unit, start.
type Var<'a> = (&'a str, &'a str, Option<&'a str>, Option<&'a str>);

fn model_description(name: &str, vars: &[Var]) -> String {
    let mut xml = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{name}\" guid=\"{{0}}\">\n  <CoSimulation modelIdentifier=\"{name}\"/>\n  <UnitDefinitions>\n    <Unit name=\"m\"><BaseUnit m=\"1\"/></Unit>\n    <Unit name=\"N\"><BaseUnit kg=\"1\" m=\"1\" s=\"-2\"/></Unit>\n    <Unit name=\"A\"><BaseUnit A=\"1\"/></Unit>\n  </UnitDefinitions>\n  <ModelVariables>\n"
    );
    for (i, (var, causality, unit, start)) in vars.iter().enumerate() {
        let variability = if *causality == "parameter" { "fixed" } else { "continuous" };
        let initial = if *causality == "output" { " initial=\"calculated\"" } else { "" };
        let unit = unit.map(|u| format!(" unit=\"{u}\"")).unwrap_or_default();
        let start = start.map(|s| format!(" start=\"{s}\"")).unwrap_or_default();
        xml.push_str(&format!(
            "    <ScalarVariable name=\"{var}\" valueReference=\"{i}\" causality=\"{causality}\" variability=\"{variability}\"{initial}>\n      <Real{unit}{start}/>\n    </ScalarVariable>\n"
        ));
    }
    xml.push_str("  </ModelVariables>\n  <ModelStructure/>\n</fmiModelDescription>\n");
    xml
}

fn write_fmu(path: &Path, name: &str, vars: &[Var]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    zip.start_file("modelDescription.xml", zip::write::SimpleFileOptions::default()).unwrap();
    zip.write_all(model_description(name, vars).as_bytes()).unwrap();
    zip.finish().unwrap();
}

/// A folder with fmus/plant.fmu (a rotor station), fmus/bearing.fmu (used twice by the good
/// system), fmus/bare.fmu (an input without a start value) and the description file.
fn setup(test: &str, description: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("rotorfmu-system-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("fmus")).unwrap();
    write_fmu(
        &dir.join("fmus/plant.fmu"),
        "plant",
        &[
            ("s1.rz", "output", Some("m"), None),
            ("s1.ry", "output", Some("m"), None),
            ("s1.Fz", "input", Some("N"), Some("0")),
            ("s1.Fy", "input", Some("N"), Some("0")),
            ("mass", "parameter", Some("m"), Some("1")),
        ],
    );
    write_fmu(
        &dir.join("fmus/bearing.fmu"),
        "bearing",
        &[
            ("rz", "input", Some("m"), Some("0")),
            ("ry", "input", Some("m"), Some("0")),
            ("i_z", "input", Some("A"), Some("0")),
            ("Fz", "output", Some("N"), None),
            ("Fy", "output", Some("N"), None),
            ("i_g", "parameter", Some("A"), Some("0.65")),
        ],
    );
    write_fmu(&dir.join("fmus/bare.fmu"), "bare", &[("speed", "input", None, None), ("rz", "input", Some("m"), Some("0"))]);
    let file = dir.join("system.toml");
    std::fs::write(&file, description).unwrap();
    (dir, file)
}

fn run_system(test: &str, description: &str) -> (Output, PathBuf, PathBuf) {
    let (dir, file) = setup(test, description);
    let out = dir.join("out.ssp");
    let output = Command::new(env!("CARGO_BIN_EXE_rotorfmu")).args(["system", file.to_str().unwrap(), "-o", out.to_str().unwrap()]).output().unwrap();
    (output, file, out)
}

const COMPONENTS: &str = r#"
[experiment]
start = 0.0
stop = 0.2
step = 1e-4

[[components]]
name = "plant"
fmu = "fmus/plant.fmu"

[[components]]
name = "b1"
fmu = "fmus/bearing.fmu"
start = { i_g = 0.0, i_z = 0.5 }

[[components]]
name = "b2"
fmu = "fmus/bearing.fmu"
"#;

/// A description of the three components above with these connections.
fn with_connections(connections: &str) -> String {
    format!("name = \"test_system\"\nconnections = [\n{connections}\n]\n{COMPONENTS}")
}

const GOOD_CONNECTIONS: &str = r#"
    "plant.s1.rz -> b1.rz",
    "plant.s1.ry -> b1.ry",
    "b1.Fz -> plant.s1.Fz",
    "b1.Fy -> plant.s1.Fy",
    "plant.s1.rz -> b2.rz",
    "plant.s1.ry -> b2.ry",
"#;

/// Asserts a refused export: non-zero exit, no archive, and one stderr line naming the
/// description file, the connection (or component) and every given piece of the reason.
fn assert_refused(output: &Output, file: &Path, out: &Path, what: &str, reason: &[&str]) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "expected a refusal, got success: {stderr}");
    assert!(!out.exists(), "a refused export wrote {}", out.display());
    let line = stderr
        .lines()
        .find(|l| l.contains(&file.display().to_string()) && l.contains(what))
        .unwrap_or_else(|| panic!("no error line naming {} and {what}:\n{stderr}", file.display()));
    for piece in reason {
        assert!(line.contains(piece), "the error does not say '{piece}':\n{line}");
    }
}

fn ssd_of(ssp: &Path) -> (String, Vec<String>) {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(ssp).unwrap()).unwrap();
    let mut names: Vec<String> = (0..zip.len()).map(|i| zip.by_index(i).unwrap().name().unwrap().to_string()).collect();
    names.sort();
    let mut ssd = String::new();
    zip.by_name("SystemStructure.ssd").unwrap().read_to_string(&mut ssd).unwrap();
    (ssd, names)
}

#[test]
fn good_system_exports_every_component_and_connection() {
    let (output, _, out) = run_system("good", &with_connections(GOOD_CONNECTIONS));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    let (ssd, names) = ssd_of(&out);
    // bearing.fmu serves two components and is in the archive once.
    assert_eq!(names, ["SystemStructure.ssd", "resources/bearing.fmu", "resources/plant.fmu"]);
    assert!(ssd.contains(r#"xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription""#), "{ssd}");
    assert!(ssd.contains(r#"version="1.0" name="test_system""#), "{ssd}");
    for (component, source) in [("plant", "plant"), ("b1", "bearing"), ("b2", "bearing")] {
        let element = format!(r#"<ssd:Component name="{component}" type="application/x-fmu-sharedlibrary" source="resources/{source}.fmu">"#);
        assert!(ssd.contains(&element), "missing {element}\n{ssd}");
    }
    let connections = [
        ("plant", "s1.rz", "b1", "rz"),
        ("plant", "s1.ry", "b1", "ry"),
        ("b1", "Fz", "plant", "s1.Fz"),
        ("b1", "Fy", "plant", "s1.Fy"),
        ("plant", "s1.rz", "b2", "rz"),
        ("plant", "s1.ry", "b2", "ry"),
    ];
    for (a, out_port, b, in_port) in connections {
        let element = format!(r#"<ssd:Connection startElement="{a}" startConnector="{out_port}" endElement="{b}" endConnector="{in_port}"/>"#);
        assert!(ssd.contains(&element), "missing {element}\n{ssd}");
    }
    assert_eq!(ssd.matches("<ssd:Connection ").count(), connections.len());
    // Connectors carry kind and unit; the bound parameter is a connector of kind parameter.
    assert!(ssd.contains(r#"<ssd:Connector name="s1.rz" kind="output"><ssc:Real unit="m"/></ssd:Connector>"#), "{ssd}");
    assert!(ssd.contains(r#"<ssd:Connector name="Fz" kind="output"><ssc:Real unit="N"/></ssd:Connector>"#), "{ssd}");
    assert!(ssd.contains(r#"<ssd:Connector name="i_g" kind="parameter"><ssc:Real unit="A"/></ssd:Connector>"#), "{ssd}");
    // Start values inline, of b1 only, in the set every component's start values are named by.
    assert!(ssd.contains(r#"<ssv:ParameterSet version="1.0" name="initialValues">"#), "{ssd}");
    assert!(ssd.contains(r#"<ssv:Parameter name="i_g"><ssv:Real value="0.0" unit="A"/></ssv:Parameter>"#), "{ssd}");
    assert!(ssd.contains(r#"<ssv:Parameter name="i_z"><ssv:Real value="0.5" unit="A"/></ssv:Parameter>"#), "{ssd}");
    assert_eq!(ssd.matches("<ssv:ParameterSet ").count(), 1);
    // An input with a start value has no connector (fmpy would drive a listed input).
    assert!(!ssd.contains(r#"<ssd:Connector name="i_z""#), "{ssd}");
    assert!(ssd.contains(r#"<ssd:DefaultExperiment startTime="0.0" stopTime="0.2">"#), "{ssd}");
    assert!(ssd.contains(r#"<osp:FixedStepAlgorithm baseStepSize="0.0001"/>"#), "{ssd}");
    assert!(ssd.contains(r#"<ssc:Unit name="N"><ssc:BaseUnit kg="1" m="1" s="-2"/></ssc:Unit>"#), "{ssd}");
    // b2's unconnected i_z keeps the FMU's start value: a warning naming it, not an error; b1's
    // i_z has a start value in the description and is not named.
    let warning = stderr.lines().find(|l| l.contains("warning") && l.contains("component 'b2'")).unwrap_or_else(|| panic!("no warning for b2:\n{stderr}"));
    assert!(warning.contains("i_z = 0"), "{warning}");
    assert!(!stderr.lines().any(|l| l.contains("warning") && l.contains("component 'b1'")), "{stderr}");
}

#[test]
fn unknown_instance_is_refused() {
    let (output, file, out) = run_system("instance", &with_connections(&format!("{GOOD_CONNECTIONS}\n\"plant.s1.rz -> b3.rz\",")));
    assert_refused(&output, &file, &out, r#"connection "plant.s1.rz" -> "b3.rz""#, &["unknown instance 'b3'", "plant, b1, b2"]);
}

#[test]
fn unknown_port_is_refused() {
    let (output, file, out) = run_system("port", &with_connections(&GOOD_CONNECTIONS.replace("plant.s1.rz -> b2.rz", "plant.s2.rz -> b2.rz")));
    assert_refused(&output, &file, &out, r#"connection "plant.s2.rz" -> "b2.rz""#, &["plant", "no variable 's2.rz'"]);
}

#[test]
fn an_input_as_start_or_an_output_as_end_is_refused() {
    let (output, file, out) = run_system("causality", &with_connections(&GOOD_CONNECTIONS.replace("\"b1.Fz -> plant.s1.Fz\"", "\"plant.s1.Fz -> b1.Fz\"")));
    let connection = r#"connection "plant.s1.Fz" -> "b1.Fz""#;
    assert_refused(&output, &file, &out, connection, &["'plant.s1.Fz' has causality input", "start of a connection must be an output"]);
    assert_refused(&output, &file, &out, "'b1.Fz' has causality output", &["end of a connection must be an input"]);
}

#[test]
fn unit_mismatch_is_refused() {
    // s1.rz [m] into i_z [A]: same axis letter, so only the unit is wrong.
    let (output, file, out) = run_system("unit", &with_connections(&format!("{GOOD_CONNECTIONS}\n\"plant.s1.rz -> b2.i_z\",")));
    assert_refused(&output, &file, &out, r#"connection "plant.s1.rz" -> "b2.i_z""#, &["unit mismatch", "plant.s1.rz has unit m", "b2.i_z has unit A"]);
}

#[test]
fn an_input_driven_twice_is_refused() {
    let (output, file, out) = run_system("twice", &with_connections(&format!("{GOOD_CONNECTIONS}\n\"b2.Fz -> plant.s1.Fz\",")));
    assert_refused(&output, &file, &out, r#"connection "b2.Fz" -> "plant.s1.Fz""#, &["already driven by \"b1.Fz\""]);
}

#[test]
fn swapped_axes_are_refused_unless_allowed() {
    let swapped = GOOD_CONNECTIONS.replace("\"plant.s1.ry -> b2.ry\"", "\"plant.s1.ry -> b2.rz\"").replace("\"plant.s1.rz -> b2.rz\"", "\"plant.s1.rz -> b2.ry\"");
    let (output, file, out) = run_system("axes", &with_connections(&swapped));
    assert_refused(&output, &file, &out, r#"connection "plant.s1.rz" -> "b2.ry""#, &["axis z is wired to axis y", "allow_axis_change"]);
    assert_refused(&output, &file, &out, r#"connection "plant.s1.ry" -> "b2.rz""#, &["axis y is wired to axis z"]);

    // The same wiring, marked as meant (a bearing mounted turned by 90 degrees), exports.
    let allowed = GOOD_CONNECTIONS
        .replace("\"plant.s1.ry -> b2.ry\"", "{ from = \"plant.s1.ry\", to = \"b2.rz\", allow_axis_change = true }")
        .replace("\"plant.s1.rz -> b2.rz\"", "{ from = \"plant.s1.rz\", to = \"b2.ry\", allow_axis_change = true }");
    let (output, _, out) = run_system("axes-allowed", &with_connections(&allowed));
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let (ssd, _) = ssd_of(&out);
    assert!(ssd.contains(r#"startElement="plant" startConnector="s1.rz" endElement="b2" endConnector="ry""#), "{ssd}");
}

#[test]
fn an_unconnected_input_without_any_start_value_is_refused() {
    let description = format!("{}\n[[components]]\nname = \"bare\"\nfmu = \"fmus/bare.fmu\"\n", with_connections(GOOD_CONNECTIONS));
    let (output, file, out) = run_system("nostart", &description);
    assert_refused(&output, &file, &out, "component 'bare'", &["the input 'speed' is not connected and has no start value"]);

    // A start value in the description settles it.
    let description = description.replace("fmu = \"fmus/bare.fmu\"\n", "fmu = \"fmus/bare.fmu\"\nstart = { speed = 3.0 }\n");
    let (output, _, out) = run_system("nostart-given", &description);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let (ssd, _) = ssd_of(&out);
    assert!(ssd.contains(r#"<ssv:Parameter name="speed"><ssv:Real value="3.0"/></ssv:Parameter>"#), "{ssd}");
}

/// The rotor speed is one quantity: unconnected `Omega` inputs of two components (a rotor and a
/// scheduled controller, say) with different start values are refused, naming both; with the
/// same value the export warns that a master must change them together.
#[test]
fn a_speed_set_twice_must_agree() {
    let speed_fmu = |dir: &Path, name: &str| write_fmu(&dir.join(format!("fmus/{name}.fmu")), name, &[("Omega", "input", None, Some("0"))]);
    let description = |rotor: f64, controller: Option<f64>| {
        let controller = controller.map(|w| format!("start = {{ Omega = {w:?} }}\n")).unwrap_or_default();
        format!("{}\n[[components]]\nname = \"spin\"\nfmu = \"fmus/spin.fmu\"\nstart = {{ Omega = {rotor:?} }}\n\n[[components]]\nname = \"lpv\"\nfmu = \"fmus/sched.fmu\"\n{controller}", with_connections(GOOD_CONNECTIONS))
    };
    for (test, rotor, controller, refused) in [("speed-differ", 151.0, Some(0.0), true), ("speed-default", 151.0, None, true), ("speed-agree", 151.0, Some(151.0), false)] {
        let (dir, file) = setup(test, &description(rotor, controller));
        speed_fmu(&dir, "spin");
        speed_fmu(&dir, "sched");
        let out = dir.join("out.ssp");
        let output = Command::new(env!("CARGO_BIN_EXE_rotorfmu")).args(["system", file.to_str().unwrap(), "-o", out.to_str().unwrap()]).output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        if refused {
            // The controller left at its FMU's start value 0 is the case that matters most.
            assert_refused(&output, &file, &out, "the rotor speed is set in 2 places with different start values", &["spin.Omega = 151", "lpv.Omega = 0"]);
        } else {
            assert!(output.status.success(), "{stderr}");
            assert!(stderr.contains("the rotor speed is set in 2 places (spin.Omega = 151, lpv.Omega = 151): a master that changes it must change every one"), "{stderr}");
        }
    }
}

#[test]
fn a_start_value_for_an_unknown_or_connected_variable_is_refused() {
    let (output, file, out) = run_system("start-unknown", &with_connections(GOOD_CONNECTIONS).replace("i_g = 0.0", "i_gg = 0.0"));
    assert_refused(&output, &file, &out, "component 'b1'", &["start.\"i_gg\"", "has no variable 'i_gg'"]);
    let (output, file, out) = run_system("start-connected", &with_connections(GOOD_CONNECTIONS).replace("i_g = 0.0", "rz = 0.001"));
    assert_refused(&output, &file, &out, "component 'b1'", &["start.\"rz\"", "connected (from \"plant.s1.rz\")"]);
}

#[test]
fn a_malformed_connection_names_the_file_and_entry() {
    let (output, file, out) = run_system("malformed", &with_connections("\"plant.s1.rz => b1.rz\","));
    assert_refused(&output, &file, &out, "connections[0]", &["expected \"instance.output -> instance.input\""]);
}

#[test]
fn a_missing_fmu_names_the_component_and_path() {
    let (output, file, out) = run_system("missing", &with_connections(GOOD_CONNECTIONS).replace("fmus/plant.fmu", "fmus/nowhere.fmu"));
    assert_refused(&output, &file, &out, "component 'plant'", &["fmus/nowhere.fmu", "cannot open"]);
}
