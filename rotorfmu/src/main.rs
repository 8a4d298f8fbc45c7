//! `rotorfmu`: writes ready-to-use FMI 2.0 Co-Simulation FMUs from description files.
//!
//! The FMU binaries describe themselves: the exporter loads the built shared library and asks
//! it (`rotorfmu_describe`) for the modelDescription.xml and documentation of a description
//! file, so the XML in the archive is produced by exactly the code that will run it.

use std::ffi::{c_char, c_int, CStr, CString};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use fmi2_export::descfile::{DescriptionFile, RESOURCE_FILE};
use fmi2_export::ffi::{DESCRIBE_DOCUMENTATION, DESCRIBE_MODEL_DESCRIPTION};

mod contact_modes;
mod design;
mod design_lpv;
mod figures;
mod platforms;
mod plot;
mod rotor_commands;
mod simulate;
mod system;
mod verify;

const USAGE: &str = "\
usage:
  rotorfmu export <description.toml> [-o <out.fmu>] [--binary <libfmu_<kind>.so>] [--binary PLATFORM=FILE ...]
      Writes an FMU for the description file. The binary defaults to libfmu_<kind>.so next to
      this executable (cargo build --release puts both in target/release). PLATFORM=FILE
      (win64, darwin64, aarch64-linux) packs a binary built elsewhere as well, after checking
      it statically: format and architecture, the 34 fmi2 exports, and for win64 that it
      imports system DLLs only (docs/FMI.md, section Other platforms).
  rotorfmu describe <description.toml> [--binary <lib.so>]
      Prints the modelDescription.xml the FMU would carry.
  rotorfmu amb-reference <inputs.csv>
      Response of the thesis bearing (Table 2.2), computed by the library directly. CSV columns
      h,i_z,i_y,rz,ry: each row's inputs are held over a step of h seconds. Prints step,Fz,Fy:
      row 0 is the equilibrium with the first inputs, row k the force after step k.
  rotorfmu campbell <rotor.toml> --speeds START:STOP:N [--modes M] [--csv FILE] [--plot FILE.svg|FILE.png]
      Campbell diagram: damped frequencies, damping ratios and whirl of the first M modes
      (default 8) at N speeds [rad/s], modes tracked across speeds. CSV columns
      omega_rad_s,mode,freq_hz,damping_ratio,whirl (stdout without --csv).
  rotorfmu modes <rotor.toml> [--speed OMEGA] [--modes M] [--shapes]
      Table of frequencies, damping and whirl at one speed; --shapes adds the r_z, r_y
      amplitude of each mode at every node.
  rotorfmu frf <rotor.toml> --from STATION --to STATION [--speed OMEGA] [--freqs START:STOP:N]
           [--csv FILE] [--plot FILE.svg|FILE.png]
      Receptance from a z force at one station to the z and y displacement at another
      (complex, per frequency in Hz), columns freq_hz,re_zz,im_zz,re_yz,im_yz,abs_zz,phase_zz_deg.
  rotorfmu design pd [--k-mb K] [--d-mb D] [--tau T] [--pairs amb_de:s5,amb_nde:s11]
           [--sample-rate HZ] [--k-i KI] [--k-s KS] [-o <controller.toml>]
      Decentralised PD gains for a target bearing stiffness K [N/m] and damping D [N s/m]
      (2.15)-(2.16): k_p = (K + k_s) / k_i, k_d = D / k_i, with the thesis bearing's k_i, k_s
      unless given. Defaults: the rig (1 MN/m, 3500 N s/m, tau 80 us, 8192 Hz). Writes a
      controller description for the controller FMU.
  rotorfmu design hinf <plant.json> [-o <report.json>]
      H-infinity synthesis (two Riccati equations, gamma iteration) on a generic augmented plant:
      JSON with A, B, C, D (arrays of rows) and the channel sizes nw, nu, nz, ny. Reports gamma,
      the closed loop's H-infinity norm computed independently, and the controller u = K y.
  rotorfmu design hinf --rotor <rotor.toml> --preset hard|soft|hard-static|soft-static [--speed OMEGA]
           [--modes N (10)] [--sensors coupling,s5,s11,nde] [--disturbances disk1,disk2,disk3,disk4|none]
           [--order K] [--sample-rate HZ] [--check-modes M] [--pd <pd-controller.toml>]
           [--report <report.json>] [-o <controller.toml>] [--damping Z] [--check-damping Z]
           [--wy-corner HZ --wy-ratio B] [--wa-corner HZ] [--wa-ratio B] [--effort current|force]
           [--inner-pd <controller.toml>]
      H-infinity design for the thesis rig (docs/CONTROL.md): the augmented plant of thesis
      Fig. 3.8 on the first N modes (default 10) at OMEGA rad/s (default 0), weights of the
      preset, balanced truncation to K states, a controller description for the controller FMU
      (continuous, discretised by the FMU at HZ, default 8192), and a report: gamma, closed-loop
      poles and peak sigma(H) with M modes (default 40) at 0, 151, 314, 628 rad/s next to the PD
      controller (default configs/rig-pd-controller.toml). Z: modal damping ratio of the design
      and check models (default 0); the --w* options change the preset's weights.
  rotorfmu plot-amb <out.svg|out.png>
      Force-current and force-displacement characteristics of the thesis bearing: nonlinear
      (2.8), saturated (2.14) and linearised (2.10), as thesis Fig. 2.6.
";

type DescribeFn = unsafe extern "C" fn(*const c_char, c_int, *mut *mut c_char) -> c_int;
type FreeFn = unsafe extern "C" fn(*mut c_char);

struct Binary {
    path: PathBuf,
    library: libloading::Library,
}

impl Binary {
    fn load(path: PathBuf) -> Result<Self, String> {
        // SAFETY: loading our own FMU library runs no initialisers besides Rust's.
        let library = unsafe { libloading::Library::new(&path) }.map_err(|e| format!("{}: cannot load the FMU binary: {e}", path.display()))?;
        Ok(Binary { path, library })
    }

    fn describe(&self, description: &str, what: c_int) -> Result<String, String> {
        let text = CString::new(description).map_err(|_| "the description file contains a NUL byte".to_string())?;
        // SAFETY: symbols exported by fmi2_export::export_fmu! with these signatures.
        unsafe {
            let describe: libloading::Symbol<DescribeFn> = self
                .library
                .get(b"rotorfmu_describe\0")
                .map_err(|e| format!("{}: not a rotorfmu FMU binary: {e}", self.path.display()))?;
            let free: libloading::Symbol<FreeFn> = self.library.get(b"rotorfmu_free_string\0").map_err(|e| e.to_string())?;
            let mut out: *mut c_char = std::ptr::null_mut();
            let code = describe(text.as_ptr(), what, &mut out);
            let message = if out.is_null() { String::new() } else { CStr::from_ptr(out).to_string_lossy().into_owned() };
            free(out);
            if code == 0 {
                Ok(message)
            } else {
                Err(message)
            }
        }
    }
}

fn default_binary(kind: &str) -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let dir = exe.parent().ok_or("cannot locate the executable's folder")?;
    let name = format!("libfmu_{}.so", kind.replace('-', "_"));
    let path = dir.join(&name);
    if path.exists() {
        Ok(path)
    } else {
        Err(format!("{} not found: build it (cargo build --release -p fmu-{kind}) or pass --binary", path.display()))
    }
}

struct Args {
    command: String,
    /// The description file, or the input / output file of the other commands.
    file: PathBuf,
    output: Option<PathBuf>,
    binary: Option<PathBuf>,
    /// `--binary PLATFORM=FILE`: binaries of other platforms, packed as they are.
    platform_binaries: Vec<(platforms::Platform, PathBuf)>,
    /// Command-specific `--name value` options and `--flag`s.
    options: std::collections::HashMap<String, String>,
}

/// Options that take a value; anything else starting with `--` is a flag.
const VALUE_OPTIONS: &[&str] = &[
    "--speeds", "--csv", "--modes", "--plot", "--speed", "--from", "--to", "--freqs", "--rotor", "--preset", "--sensors", "--disturbances", "--order", "--sample-rate",
    "--check-modes", "--pd", "--inner-pd", "--report", "--wy-corner", "--wy-ratio", "--wa-corner", "--wa-ratio", "--effort", "--damping",
    "--check-damping", "--fmu", "--k-mb", "--d-mb", "--tau", "--pairs", "--k-i", "--k-s",
    // contact-modes
    "--omega", "--station", "--disk", "--eps", "--force", "--clearance", "--mu", "--beta", "--omega-c", "--omega-c-range", "--points",
];
const FLAGS: &[&str] = &["--shapes"];

fn usage() -> String {
    format!("{USAGE}{}{}{}{}{}", design_lpv::USAGE, system::USAGE, simulate::USAGE, verify::USAGE, contact_modes::USAGE)
}

fn parse_args() -> Result<Args, String> {
    let mut args = std::env::args().skip(1);
    let mut command = args.next().ok_or_else(usage)?;
    if command == "-h" || command == "--help" {
        return Err(usage());
    }
    if command == "design" {
        let kind = args.next().ok_or_else(|| format!("design: which design? (pd, hinf, lpv)\n{USAGE}"))?;
        command = format!("design {kind}");
    }
    let mut file = None;
    let mut output = None;
    let mut binary = None;
    let mut platform_binaries = Vec::new();
    let mut options = std::collections::HashMap::new();
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "-o" | "--output" => output = Some(PathBuf::from(args.next().ok_or("-o needs a file name")?)),
            "--binary" => {
                let value = args.next().ok_or("--binary needs a file name (or PLATFORM=FILE)")?;
                // PLATFORM=FILE packs a binary built elsewhere; a plain FILE is this machine's.
                match value.split_once('=').map(|(p, f)| (platforms::Platform::parse(p), p, f)) {
                    Some((Some(platforms::Platform::Linux64), _, f)) => binary = Some(PathBuf::from(f)),
                    Some((Some(platform), _, f)) => {
                        if platform_binaries.iter().any(|(p, _)| *p == platform) {
                            return Err(format!("--binary {value}: a second binary for {}", platform.folder()));
                        }
                        platform_binaries.push((platform, PathBuf::from(f)));
                    }
                    Some((None, p, _)) if !p.contains('/') => {
                        let known: Vec<&str> = platforms::PLATFORMS.iter().map(|p| p.folder()).collect();
                        return Err(format!("--binary {value}: unknown platform '{p}' (known: {})", known.join(", ")));
                    }
                    _ => binary = Some(PathBuf::from(value)),
                }
            }
            s if VALUE_OPTIONS.contains(&s) => {
                let value = args.next().ok_or_else(|| format!("{s} needs a value"))?;
                options.insert(s.to_string(), value);
            }
            s if FLAGS.contains(&s) => {
                options.insert(s.to_string(), String::new());
            }
            s if s.starts_with('-') => return Err(format!("unknown option '{s}'\n{USAGE}")),
            s if file.is_none() => file = Some(PathBuf::from(s)),
            s => return Err(format!("unexpected argument '{s}'\n{USAGE}")),
        }
    }
    // `design hinf --rotor <rotor.toml>` takes its input file from the option.
    let file = match (file, options.get("--rotor")) {
        (Some(_), Some(_)) if command == "design hinf" => return Err(format!("design hinf: give a plant JSON or --rotor, not both\n{USAGE}")),
        (Some(f), _) => f,
        (None, Some(r)) if command == "design hinf" => PathBuf::from(r),
        // `design pd` reads no file.
        (None, _) if command == "design pd" => PathBuf::new(),
        _ => return Err(format!("missing the file argument\n{USAGE}")),
    };
    Ok(Args { command, file, output, binary, platform_binaries, options })
}

fn write_fmu(
    out: &Path,
    xml: &str,
    html: &str,
    description: &str,
    binary: &Path,
    model_identifier: &str,
    others: &[(platforms::Platform, Vec<u8>)],
) -> Result<(), String> {
    let so = std::fs::read(binary).map_err(|e| format!("{}: {e}", binary.display()))?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let file = std::fs::File::create(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let deflated = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut entries: Vec<(String, &[u8], u32)> = vec![
        ("modelDescription.xml".into(), xml.as_bytes(), 0o644),
        (format!("binaries/linux64/{model_identifier}.so"), &so, 0o755),
        (format!("resources/{RESOURCE_FILE}"), description.as_bytes(), 0o644),
        ("documentation/index.html".into(), html.as_bytes(), 0o644),
    ];
    for (platform, bytes) in others {
        entries.push((platform.file_name(model_identifier), bytes, 0o755));
    }
    for (name, bytes, mode) in entries {
        zip.start_file(name.as_str(), deflated.unix_permissions(mode)).map_err(|e| format!("{}: {e}", out.display()))?;
        zip.write_all(bytes).map_err(|e| format!("{}: {e}", out.display()))?;
    }
    zip.finish().map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(())
}

/// Writes the FMU of a description text (`origin` names its file in messages): the binary's
/// modelDescription and documentation for it, the binary (default: libfmu_<kind>.so next to
/// this executable) and the text as resources/description.toml.
pub fn export_description(text: &str, origin: &Path, out: &Path, binary: Option<&Path>, others: &[(platforms::Platform, PathBuf)]) -> Result<(), String> {
    let at = origin.display();
    let file = DescriptionFile::parse(text).map_err(|e| format!("{at}: {e}"))?;
    let binary_path = match binary {
        Some(p) => p.to_path_buf(),
        None => default_binary(&file.fmu).map_err(|e| format!("{at}: fmu = \"{}\": {e}", file.fmu))?,
    };
    let binary = Binary::load(binary_path.clone())?;
    let xml = binary.describe(text, DESCRIBE_MODEL_DESCRIPTION).map_err(|e| format!("{at}: {e}"))?;
    let html = binary.describe(text, DESCRIBE_DOCUMENTATION).map_err(|e| format!("{at}: {e}"))?;
    let identifier = model_identifier_of(&xml).ok_or("the binary produced a modelDescription without modelIdentifier")?;
    // Binaries built elsewhere: checked statically, since they cannot be loaded here.
    let mut packed = Vec::new();
    for (platform, path) in others {
        let label = format!("--binary {}={}", platform.folder(), path.display());
        let bytes = std::fs::read(path).map_err(|e| format!("{label}: cannot read it: {e}"))?;
        platforms::check_binary(*platform, &bytes, &[]).map_err(|e| format!("{label}: {e}"))?;
        packed.push((*platform, bytes));
    }
    write_fmu(out, &xml, &html, text, &binary_path, identifier, &packed)?;
    let platforms: Vec<&str> = std::iter::once("linux64").chain(packed.iter().map(|(p, _)| p.folder())).collect();
    eprintln!("wrote {} ({} from {at}; binaries: {})", out.display(), identifier, platforms.join(", "));
    Ok(())
}

fn model_identifier_of(xml: &str) -> Option<&str> {
    let start = xml.find("modelIdentifier=\"")? + "modelIdentifier=\"".len();
    let len = xml[start..].find('"')?;
    Some(&xml[start..start + len])
}

/// `amb-reference`: the library's answer, for comparing masters' results with.
fn amb_reference(path: &Path) -> Result<(), String> {
    use rotorsim::amb::{Amb, AmbParameters};
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate().skip(1).filter(|(_, l)| !l.trim().is_empty()) {
        let fields: Result<Vec<f64>, _> = line.split(',').map(|f| f.trim().parse::<f64>()).collect();
        match fields {
            Ok(f) if f.len() == 5 && f.iter().all(|x| x.is_finite()) && f[0] > 0.0 => rows.push(f),
            _ => {
                return Err(format!(
                    "{}: line {}: expected h > 0 and 4 finite numbers (h,i_z,i_y,rz,ry), got '{line}'",
                    path.display(),
                    n + 1
                ))
            }
        }
    }
    let first = rows.first().ok_or_else(|| format!("{}: no data rows", path.display()))?;
    let mut amb = Amb::new(AmbParameters::thesis()).map_err(|e| e.to_string())?;
    amb.settle([first[1], first[2]], [first[3], first[4]]).map_err(|e| format!("{}: line 2: {e}", path.display()))?;
    let mut out = String::from("step,Fz,Fy\n");
    let [fz, fy] = amb.force_on_rotor();
    out.push_str(&format!("0,{fz:?},{fy:?}\n"));
    for (n, row) in rows.iter().enumerate() {
        amb.step([row[1], row[2]], [row[3], row[4]], row[0]).map_err(|e| format!("{}: line {}: {e}", path.display(), n + 2))?;
        let [fz, fy] = amb.force_on_rotor();
        out.push_str(&format!("{},{fz:?},{fy:?}\n", n + 1));
    }
    print!("{out}");
    Ok(())
}

fn design_hinf_rig(args: &Args) -> Result<(), String> {
    let o = &args.options;
    let number = |name: &str, default: f64| -> Result<f64, String> {
        match o.get(name) {
            None => Ok(default),
            Some(v) => v.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| format!("{name} {v}: not a finite number")),
        }
    };
    let count = |name: &str| -> Result<Option<usize>, String> {
        o.get(name).map(|v| v.parse::<usize>().ok().filter(|&n| n > 0).ok_or_else(|| format!("{name} {v}: not a positive integer"))).transpose()
    };
    // A comma-separated list of rotor stations; "none" for an empty one.
    let station_list = |name: &str| -> Result<Option<Vec<String>>, String> {
        match o.get(name).map(String::as_str) {
            None => Ok(None),
            Some("none") => Ok(Some(Vec::new())),
            Some(v) if v.split(',').any(|s| s.trim().is_empty()) => Err(format!("{name} {v}: a comma-separated list of station names (or none)")),
            Some(v) => Ok(Some(v.split(',').map(|s| s.trim().to_string()).collect())),
        }
    };
    let preset = o.get("--preset").ok_or_else(|| format!("design hinf --rotor: --preset hard|soft|hard-static|soft-static is required\n{USAGE}"))?;
    let pd = o.get("--pd").map(PathBuf::from).unwrap_or_else(|| PathBuf::from("configs/rig-pd-controller.toml"));
    let report = o.get("--report").map(PathBuf::from);
    let plot = o.get("--plot").map(PathBuf::from);
    let sample_rate = number("--sample-rate", 8192.0)?;
    if !(sample_rate > 0.0) {
        return Err(format!("--sample-rate {sample_rate}: must be > 0 [Hz]"));
    }
    let inner_pd = o.get("--inner-pd").map(PathBuf::from);
    let command_line = std::iter::once("rotorfmu".to_string()).chain(std::env::args().skip(1)).collect::<Vec<_>>().join(" ");
    design::hinf_rig_with_inner_pd(&design::RigDesignArgs {
        rotor: &args.file,
        preset: preset.clone(),
        speed: number("--speed", 0.0)?,
        modes: count("--modes")?.unwrap_or(10),
        order: count("--order")?,
        sample_rate,
        check_modes: count("--check-modes")?.unwrap_or(40),
        pd_controller: &pd,
        output: args.output.as_deref(),
        report: report.as_deref(),
        plot: plot.as_deref(),
        command_line,
        weight_overrides: design::WeightOverrides {
            displacement_corner_hz: o.get("--wy-corner").map(|_| number("--wy-corner", 0.0)).transpose()?,
            displacement_ratio: o.get("--wy-ratio").map(|_| number("--wy-ratio", 1.0)).transpose()?,
            effort_corner_hz: o.get("--wa-corner").map(|_| number("--wa-corner", 0.0)).transpose()?,
            effort_ratio: o.get("--wa-ratio").map(|_| number("--wa-ratio", 1.0)).transpose()?,
            effort_signal: match o.get("--effort").map(String::as_str) {
                None => None,
                Some("current") => Some(rotorsim::control::amb_plant::EffortSignal::Current),
                Some("force") => Some(rotorsim::control::amb_plant::EffortSignal::Force),
                Some(other) => return Err(format!("--effort {other}: current or force")),
            },
        },
        design_damping: number("--damping", 0.0)?,
        check_damping: number("--check-damping", 0.0)?,
        sensors: station_list("--sensors")?,
        disturbances: station_list("--disturbances")?,
    }, inner_pd.as_deref())
}

fn run() -> Result<(), String> {
    let args = parse_args()?;
    match args.command.as_str() {
        "amb-reference" => return amb_reference(&args.file),
        "plot-amb" => return figures::amb_characteristics(&args.file),
        "campbell" => return rotor_commands::campbell(&args.file, &args.options),
        "modes" => return rotor_commands::modes(&args.file, &args.options),
        "frf" => return rotor_commands::frf(&args.file, &args.options),
        "contact-modes" => return contact_modes::run(&args.file, &args.options),
        "design hinf" if args.options.contains_key("--rotor") => return design_hinf_rig(&args),
        "design hinf" => return design::hinf(&args.file, args.output.as_deref()),
        "design pd" => return design::pd(&args.options, args.output.as_deref()),
        "system" => return system::export(&args.file, args.output.as_deref(), args.options.get("--fmu").map(Path::new), args.binary.as_deref(), &args.platform_binaries),
        "describe" | "export" => {}
        other => return Err(format!("unknown command '{other}'\n{USAGE}")),
    }
    let path = &args.file;
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let file = DescriptionFile::parse(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let binary_path = match &args.binary {
        Some(p) => p.clone(),
        None => default_binary(&file.fmu).map_err(|e| format!("{}: fmu = \"{}\": {e}", path.display(), file.fmu))?,
    };
    let binary = Binary::load(binary_path.clone())?;
    let xml = binary.describe(&text, DESCRIBE_MODEL_DESCRIPTION).map_err(|e| format!("{}: {e}", path.display()))?;
    match args.command.as_str() {
        "describe" => {
            print!("{xml}");
            Ok(())
        }
        "export" => {
            let identifier = model_identifier_of(&xml).ok_or("the binary produced a modelDescription without modelIdentifier")?;
            let out = args.output.clone().unwrap_or_else(|| PathBuf::from(format!("{identifier}.fmu")));
            export_description(&text, path, &out, Some(&binary_path), &args.platform_binaries)
        }
        other => Err(format!("unknown command '{other}'\n{USAGE}")),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("verify") => return verify::main(&args[1..]),
        Some("design") if args.get(1).map(String::as_str) == Some("lpv") => {
            return match design_lpv::main(&args[2..]) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("rotorfmu: {e}");
                    ExitCode::FAILURE
                }
            };
        }
        Some("simulate") => return simulate::main(&args[1..]),
        // Hidden: one dynamic probe of `verify`, run in a child process (verify/probe.rs).
        Some("__verify-probe") if args.len() == 3 => return verify::probe_main(&args[1], Path::new(&args[2])),
        _ => {}
    }
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("rotorfmu: {message}");
            ExitCode::FAILURE
        }
    }
}
