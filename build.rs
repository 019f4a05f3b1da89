//! Generates the PETSc binding from the system PETSc with bindgen and links `petsc_real`.
//!
//! PETSc is found with `pkg-config petsc` (Debian: `libpetsc-real-dev`); its Cflags lack the MPI
//! headers, which come from `pkg-config ompi-c` (Debian: `libopenmpi-dev`). bindgen needs libclang
//! (Debian: `libclang-dev`). Missing pieces stop the build with one message naming the packages.
//! The Rust side assumes 32-bit `PetscInt` and real double `PetscScalar`; `petscconf.h` is checked
//! for that here, and the generated sizes are asserted again at compile time in `src/petsc/sys.rs`.

use std::env;
use std::path::PathBuf;

const PACKAGES: &str = "libpetsc-real-dev libopenmpi-dev openmpi-bin libclang-dev clang pkg-config";

fn fail(what: &str) -> ! {
    eprintln!();
    eprintln!("error: rubberfric cannot be built: {what}");
    eprintln!("       On Debian 12 install the build dependencies with");
    eprintln!("           apt-get install {PACKAGES}");
    eprintln!("       or run scripts/setup, which installs them.");
    eprintln!();
    std::process::exit(1);
}

fn main() {
    println!("cargo:rerun-if-changed=src/petsc/wrapper.h");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=PKG_CONFIG_PATH");

    let petsc = pkg_config::Config::new()
        .cargo_metadata(false)
        .probe("petsc")
        .unwrap_or_else(|e| fail(&format!("PETSc was not found by pkg-config ({e})")));
    let ompi = pkg_config::Config::new()
        .cargo_metadata(false)
        .probe("ompi-c")
        .unwrap_or_else(|e| {
            fail(&format!(
                "OpenMPI headers were not found by pkg-config ({e})"
            ))
        });

    check_petsc_configuration(&petsc.include_paths);

    for dir in &petsc.link_paths {
        println!("cargo:rustc-link-search=native={}", dir.display());
        println!("cargo:rustc-link-arg=-Wl,-rpath,{}", dir.display());
    }
    let petsc_lib = petsc
        .libs
        .iter()
        .find(|l| l.starts_with("petsc"))
        .cloned()
        .unwrap_or_else(|| "petsc_real".to_string());
    println!("cargo:rustc-link-lib=dylib={petsc_lib}");
    for dir in &ompi.link_paths {
        println!("cargo:rustc-link-search=native={}", dir.display());
    }
    println!("cargo:rustc-link-lib=dylib=mpi");

    let mut builder = bindgen::Builder::default()
        .header("src/petsc/wrapper.h")
        .allowlist_function("(Petsc|Vec|Mat|KSP|PC|SNES|IS)[A-Za-z0-9_]*")
        .allowlist_type("(Petsc|Vec|Mat|KSP|PC|SNES|IS|Insert|Norm|Scatter)[A-Za-z0-9_]*")
        .allowlist_var("(PETSC|MAT|SNES|KSP|PC|VEC|NORM|INSERT|ADD|SCATTER)_[A-Za-z0-9_]*")
        .allowlist_var("ompi_mpi_comm_(world|self|null)")
        .default_enum_style(bindgen::EnumVariation::Consts)
        .layout_tests(false)
        .generate_comments(false)
        .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()));
    for dir in petsc.include_paths.iter().chain(ompi.include_paths.iter()) {
        builder = builder.clang_arg(format!("-I{}", dir.display()));
    }

    // bindgen panics when libclang cannot be loaded; turn that into the same clear message.
    let generated =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || builder.generate()))
            .unwrap_or_else(|_| {
                fail("bindgen could not load libclang (is libclang-dev installed?)")
            });
    let bindings =
        generated.unwrap_or_else(|e| fail(&format!("bindgen failed on the PETSc headers ({e})")));
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    bindings
        .write_to_file(out.join("petsc_bindings.rs"))
        .unwrap_or_else(|e| fail(&format!("cannot write the PETSc binding ({e})")));
}

/// Refuses PETSc builds whose scalar or index types differ from what the Rust side assumes.
fn check_petsc_configuration(include_paths: &[PathBuf]) {
    let conf = include_paths
        .iter()
        .map(|d| d.join("petscconf.h"))
        .find(|p| p.exists())
        .unwrap_or_else(|| fail("petscconf.h is missing from the PETSc include paths"));
    let text = std::fs::read_to_string(&conf)
        .unwrap_or_else(|e| fail(&format!("cannot read {} ({e})", conf.display())));
    let defined = |name: &str| {
        text.lines().any(|l| {
            l.trim_start().starts_with("#define") && l.split_whitespace().nth(1) == Some(name)
        })
    };
    if defined("PETSC_USE_64BIT_INDICES") {
        fail("this PETSc uses 64-bit PetscInt; rubberfric needs the 32-bit build (libpetsc-real-dev)");
    }
    if defined("PETSC_USE_COMPLEX") {
        fail(
            "this PETSc uses complex scalars; rubberfric needs the real build (libpetsc-real-dev)",
        );
    }
    if !defined("PETSC_USE_REAL_DOUBLE") {
        fail("this PETSc does not use double precision; rubberfric needs PetscReal = f64");
    }
}
