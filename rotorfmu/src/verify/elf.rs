//! The binary, read as ELF without loading it: which `fmi2*` functions it exports (dynsym,
//! defined, global or weak functions) and which GLIBC symbol versions it needs
//! (`.gnu.version_r`, the Verneed records the dynamic linker checks at load time).

use object::elf::{FileHeader64, EM_X86_64, SHT_DYNSYM, STB_GLOBAL, STB_WEAK, STT_FUNC, STT_GNU_IFUNC};
use object::read::elf::{FileHeader, Sym};
use object::Endianness;

/// The 34 functions of the FMI 2.0 Co-Simulation API (FMI 2.0, 2.1 and 4.2): 25 common + 9 CS.
pub const FMI2_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

pub struct ElfInfo {
    pub exported_functions: Vec<String>,
    /// GLIBC_x.y versions needed, sorted oldest first.
    pub glibc_versions: Vec<String>,
    /// Libraries named in Verneed records (libc.so.6, libm.so.6, ...).
    pub needed_libraries: Vec<String>,
}

pub fn read(data: &[u8]) -> Result<ElfInfo, String> {
    let header = FileHeader64::<Endianness>::parse(data).map_err(|e| format!("not a 64-bit ELF file: {e}"))?;
    let endian = header.endian().map_err(|e| e.to_string())?;
    if header.e_machine(endian) != EM_X86_64 {
        return Err(format!("ELF machine {} is not x86-64 (EM_X86_64 = {EM_X86_64}), as linux64 requires", header.e_machine(endian)));
    }
    let sections = header.sections(endian, data).map_err(|e| format!("section table: {e}"))?;
    let dynsym = sections.symbols(endian, data, SHT_DYNSYM).map_err(|e| format!(".dynsym: {e}"))?;
    let mut exported_functions = Vec::new();
    for sym in dynsym.iter() {
        let bind = sym.st_bind();
        let kind = sym.st_type();
        if sym.is_undefined(endian) || !(bind == STB_GLOBAL || bind == STB_WEAK) || !(kind == STT_FUNC || kind == STT_GNU_IFUNC) {
            continue;
        }
        if let Ok(name) = sym.name(endian, dynsym.strings()) {
            exported_functions.push(String::from_utf8_lossy(name).into_owned());
        }
    }
    let mut glibc_versions = Vec::new();
    let mut needed_libraries = Vec::new();
    if let Some((mut needs, link)) = sections.gnu_verneed(endian, data).map_err(|e| format!(".gnu.version_r: {e}"))? {
        let strings = sections.strings(endian, data, link).map_err(|e| format!(".gnu.version_r strings: {e}"))?;
        while let Some((need, mut aux)) = needs.next().map_err(|e| format!(".gnu.version_r: {e}"))? {
            if let Ok(file) = need.file(endian, strings) {
                needed_libraries.push(String::from_utf8_lossy(file).into_owned());
            }
            while let Some(a) = aux.next().map_err(|e| format!(".gnu.version_r: {e}"))? {
                if let Ok(name) = a.name(endian, strings) {
                    let name = String::from_utf8_lossy(name).into_owned();
                    if name.starts_with("GLIBC_") && !glibc_versions.contains(&name) {
                        glibc_versions.push(name);
                    }
                }
            }
        }
    }
    glibc_versions.sort_by_key(|v| version_key(v));
    Ok(ElfInfo { exported_functions, glibc_versions, needed_libraries })
}

/// GLIBC_2.14 -> [2, 14]; GLIBC_PRIVATE and the like sort last.
pub fn version_key(v: &str) -> Vec<u32> {
    let numbers: Option<Vec<u32>> = v.trim_start_matches("GLIBC_").split('.').map(|p| p.parse().ok()).collect();
    numbers.unwrap_or_else(|| vec![u32::MAX])
}
