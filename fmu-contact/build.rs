fn main() {
    // The allocation-counting test interposes malloc; the test executable must export it so the
    // FMU shared library's calls resolve to it.
    println!("cargo:rustc-link-arg-tests=-Wl,--export-dynamic");
}
