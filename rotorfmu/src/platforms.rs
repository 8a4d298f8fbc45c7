//! FMU binaries of other platforms than this machine's (`rotorfmu export --binary win64=...`,
//! `rotorfmu verify`): read statically with the `object` crate, since they cannot be loaded here.
//! A binary must be a shared library of its platform's format and architecture and export the
//! 34 fmi2 functions of the Co-Simulation API; a win64 DLL may import system DLLs only, because
//! a master loads the FMU on machines that have nothing else (FMI 2.0, 2.1.6: an FMU brings
//! what it needs).

use object::{Architecture, BinaryFormat, Object, ObjectKind};

use crate::verify::elf::FMI2_FUNCTIONS;

/// The platforms an FMU can carry binaries for: the FMI 2.0 folder names, and aarch64-linux
/// (the FMI 3.0 name; FMI 2.0 defines none for 64-bit ARM).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    Linux64,
    Win64,
    Darwin64,
    Aarch64Linux,
}

pub const PLATFORMS: [Platform; 4] = [Platform::Linux64, Platform::Win64, Platform::Darwin64, Platform::Aarch64Linux];

impl Platform {
    pub fn parse(name: &str) -> Option<Self> {
        PLATFORMS.into_iter().find(|p| p.folder() == name)
    }

    /// The folder under `binaries/`.
    pub fn folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Darwin64 => "darwin64",
            Platform::Aarch64Linux => "aarch64-linux",
        }
    }

    /// The file name of the binary of model `identifier` (FMI 2.0, 2.3).
    pub fn file_name(self, identifier: &str) -> String {
        let extension = match self {
            Platform::Linux64 | Platform::Aarch64Linux => "so",
            Platform::Win64 => "dll",
            Platform::Darwin64 => "dylib",
        };
        format!("binaries/{}/{identifier}.{extension}", self.folder())
    }

    fn expected(self) -> (BinaryFormat, Architecture, &'static str) {
        match self {
            Platform::Linux64 => (BinaryFormat::Elf, Architecture::X86_64, "an x86-64 ELF shared library"),
            Platform::Win64 => (BinaryFormat::Pe, Architecture::X86_64, "an x86-64 PE DLL"),
            Platform::Darwin64 => (BinaryFormat::MachO, Architecture::X86_64, "an x86-64 Mach-O dynamic library"),
            Platform::Aarch64Linux => (BinaryFormat::Elf, Architecture::Aarch64, "an AArch64 ELF shared library"),
        }
    }
}

/// Windows DLLs every 64-bit Windows has: the kernel, the C runtimes that ship with the system
/// (msvcrt, the universal CRT and its api-ms-win-* forwarders) and the usual system libraries.
/// Anything else (a compiler's runtime such as libgcc_s_seh-1.dll or vcruntime140.dll, a
/// library of the author's) must be linked statically or the FMU does not load elsewhere.
const WINDOWS_SYSTEM_DLLS: &[&str] = &[
    "kernel32.dll", "ntdll.dll", "kernelbase.dll", "user32.dll", "advapi32.dll", "ws2_32.dll", "bcrypt.dll", "bcryptprimitives.dll",
    "msvcrt.dll", "ucrtbase.dll", "shell32.dll", "ole32.dll", "oleaut32.dll", "userenv.dll", "secur32.dll", "crypt32.dll", "synchronization.dll",
];

fn is_windows_system_dll(name: &str) -> bool {
    let name = name.to_ascii_lowercase();
    WINDOWS_SYSTEM_DLLS.contains(&name.as_str()) || name.starts_with("api-ms-win-") || name.starts_with("ext-ms-win-")
}

/// What a checked binary is, for reports.
#[derive(Debug, Default)]
pub struct BinaryFacts {
    pub imported_libraries: Vec<String>,
}

/// Checks `data` as the binary of `platform`: format, architecture, a shared library, the 34
/// fmi2 exports and (win64) system imports only. The error says which and why.
/// `companions`: the other files of the binary's folder in the FMU, which a win64 DLL may import
/// too (FMI 2.0, 2.3 lets an FMU carry the DLLs it needs there).
pub fn check_binary(platform: Platform, data: &[u8], companions: &[String]) -> Result<BinaryFacts, String> {
    let (format, architecture, what) = platform.expected();
    let file = object::File::parse(data).map_err(|e| format!("not a shared library {platform} can load ({what} expected): {e}", platform = platform.folder()))?;
    if file.format() != format || file.architecture() != architecture {
        let kind = match file.format() {
            BinaryFormat::Elf => "an ELF",
            BinaryFormat::Pe => "a PE",
            BinaryFormat::MachO => "a Mach-O",
            _ => "an object",
        };
        return Err(format!("{kind} file for {:?}, where {} needs {what}", file.architecture(), platform.folder()));
    }
    if file.kind() != ObjectKind::Dynamic {
        return Err(format!("a {:?} object, not a shared library ({what} expected)", file.kind()));
    }
    let exports = file.exports().map_err(|e| format!("its export table: {e}"))?;
    let exported: Vec<String> = exports
        .iter()
        .map(|e| {
            let name = String::from_utf8_lossy(e.name()).into_owned();
            // Mach-O prefixes C symbols with an underscore.
            match (platform, name.strip_prefix('_')) {
                (Platform::Darwin64, Some(stripped)) => stripped.to_string(),
                _ => name,
            }
        })
        .collect();
    let missing: Vec<&str> = FMI2_FUNCTIONS.iter().copied().filter(|f| !exported.iter().any(|e| e == f)).collect();
    if !missing.is_empty() {
        return Err(format!("{} of the 34 fmi2 functions are not exported: {}", missing.len(), missing.join(", ")));
    }
    let mut facts = BinaryFacts::default();
    if platform == Platform::Win64 {
        let imports = file.imports().map_err(|e| format!("its import table: {e}"))?;
        for import in imports {
            let library = String::from_utf8_lossy(import.library()).into_owned();
            if !facts.imported_libraries.contains(&library) {
                facts.imported_libraries.push(library);
            }
        }
        let carried = |l: &str| companions.iter().any(|c| c.eq_ignore_ascii_case(l));
        let foreign: Vec<&String> = facts.imported_libraries.iter().filter(|l| !is_windows_system_dll(l) && !carried(l)).collect();
        if !foreign.is_empty() {
            return Err(format!(
                "imports DLLs that are neither part of Windows nor in the FMU: {} (link them statically or ship them in binaries/win64/; system DLLs: {})",
                foreign.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", "),
                "kernel32, msvcrt, ucrtbase, api-ms-win-*, ..."
            ));
        }
    }
    Ok(facts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn platform_names_and_file_names() {
        assert_eq!(Platform::parse("win64"), Some(Platform::Win64));
        assert_eq!(Platform::parse("win32"), None);
        assert_eq!(Platform::Win64.file_name("amb"), "binaries/win64/amb.dll");
        assert_eq!(Platform::Darwin64.file_name("amb"), "binaries/darwin64/amb.dylib");
        assert_eq!(Platform::Aarch64Linux.file_name("amb"), "binaries/aarch64-linux/amb.so");
        assert!(is_windows_system_dll("KERNEL32.dll") && is_windows_system_dll("api-ms-win-crt-runtime-l1-1-0.dll"));
        assert!(!is_windows_system_dll("libgcc_s_seh-1.dll") && !is_windows_system_dll("VCRUNTIME140.dll"));
    }

    #[test]
    fn refuses_what_is_no_binary_at_all() {
        let err = check_binary(Platform::Win64, b"MZ not really", &[]).unwrap_err();
        assert!(err.contains("win64") && err.contains("PE DLL"), "{err}");
    }
}
