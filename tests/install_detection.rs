//! `./run deps --dry-run --root DIR`: the install detection run against fake system trees, so a
//! machine that already has everything (CI's) still tests what a fresh one would install.

use std::fs;
use std::path::Path;
use std::process::Command;

fn touch(root: &Path, rel: &str, executable: bool) {
    let p = root.join(rel);
    fs::create_dir_all(p.parent().unwrap()).unwrap();
    fs::write(&p, "").unwrap();
    if executable {
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(&p, fs::Permissions::from_mode(0o755)).unwrap();
    }
}

fn symlink(root: &Path, rel: &str, target: &str) {
    let p = root.join(rel);
    fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::os::unix::fs::symlink(target, p).unwrap();
}

/// The report of `./run deps --dry-run --root <root>` (LIBCLANG_PATH and HDF5_DIR cleared).
fn dry_run(root: &Path) -> String {
    dry_run_with(root, &[])
}

/// [`dry_run`] with more options to `./run deps` (e.g. `--mpich`).
fn dry_run_with(root: &Path, options: &[&str]) -> String {
    let out = Command::new("bash")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/run"))
        .args(["deps", "--dry-run"])
        .args(options)
        .arg("--root")
        .arg(root)
        .env_remove("LIBCLANG_PATH")
        .env_remove("HDF5_DIR")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

fn line<'a>(report: &'a str, what: &str) -> &'a str {
    report
        .lines()
        .find(|l| l.contains(&format!("{what}:")))
        .unwrap_or_else(|| panic!("no '{what}' line in\n{report}"))
}

/// The report's `what` line ends with `tail` (the whole report on failure).
fn assert_ends(report: &str, what: &str, tail: &str) {
    assert!(line(report, what).ends_with(tail), "{report}");
}

/// A fresh Debian 12 has libclang-cpp14 (libclang-cpp.so.14) but not libclang: that is not
/// what bindgen loads, so libclang-dev must be installed.
#[test]
fn libclang_cpp_alone_is_not_libclang() {
    let root = tempdir("cpp-only");
    touch(&root, "usr/lib/llvm-14/lib/libclang-cpp.so.14", false);
    let r = dry_run(&root);
    assert_ends(&r, "libclang", "missing");
    assert!(line(&r, "would install").contains("libclang-dev"), "{r}");
}

/// libclang, OpenMPI's parallel HDF5 and Python's venv and ensurepip, as Debian places them.
fn touch_openmpi_libs_and_python(root: &Path) {
    touch(root, "usr/lib/llvm-14/lib/libclang.so.1", false);
    touch(
        root,
        "usr/lib/x86_64-linux-gnu/hdf5/openmpi/libhdf5.so",
        false,
    );
    touch(root, "usr/lib/python3.11/venv/__init__.py", false);
    touch(root, "usr/lib/python3.11/ensurepip/__init__.py", false);
}

#[test]
fn a_complete_openmpi_tree_needs_nothing() {
    let root = tempdir("complete");
    for bin in ["usr/bin/mpirun", "usr/bin/mpicc", "usr/bin/pkg-config"] {
        touch(&root, bin, true);
    }
    touch_openmpi_libs_and_python(&root);
    let r = dry_run(&root);
    assert!(line(&r, "libclang").contains("libclang.so.1"), "{r}");
    assert_ends(&r, "would install", "nothing");
}

/// Under MPICH the parallel HDF5 to install is the MPICH build, never OpenMPI's.
#[test]
fn mpich_gets_the_mpich_hdf5() {
    let root = tempdir("mpich");
    for bin in ["usr/bin/mpirun", "usr/bin/mpicc", "usr/bin/mpichversion"] {
        touch(&root, bin, true);
    }
    let r = dry_run(&root);
    assert!(line(&r, "MPI").contains("mpich"), "{r}");
    let install = line(&r, "would install");
    assert!(
        install.contains("libhdf5-mpich-dev") && !install.contains("openmpi"),
        "{r}"
    );
}

/// Debian's OpenMPI as the default (`mpirun` -> `mpirun.openmpi` -> `orterun`, as the
/// alternatives resolve) with its HDF5, and every other need met.
fn openmpi_default_tree(name: &str) -> std::path::PathBuf {
    let root = tempdir(name);
    touch(&root, "usr/bin/orterun", true);
    symlink(&root, "usr/bin/mpirun.openmpi", "orterun");
    symlink(&root, "usr/bin/mpirun", "mpirun.openmpi");
    for bin in ["usr/bin/mpicc", "usr/bin/pkg-config"] {
        touch(&root, bin, true);
    }
    touch_openmpi_libs_and_python(&root);
    root
}

/// Debian's MPICH installed beside it: its own names, its HDF5 under hdf5/mpich.
fn add_mpich_beside(root: &Path) {
    touch(root, "usr/bin/mpiexec.hydra", true);
    symlink(root, "usr/bin/mpiexec.mpich", "mpiexec.hydra");
    for bin in ["usr/bin/mpicc.mpich", "usr/bin/mpichversion"] {
        touch(root, bin, true);
    }
    touch(
        root,
        "usr/lib/x86_64-linux-gnu/hdf5/mpich/libhdf5.so",
        false,
    );
}

/// MPICH installed beside the default OpenMPI (what `./run test-mpich` does) leaves the default
/// OpenMPI: mpichversion on PATH does not make `./run` build or install for MPICH.
#[test]
fn mpich_beside_the_default_openmpi_keeps_openmpi() {
    let root = openmpi_default_tree("both");
    add_mpich_beside(&root);
    let r = dry_run_with(&root, &["--mpich"]);
    assert_ends(&r, "MPI", "(openmpi)");
    assert!(line(&r, "parallel HDF5").contains("hdf5/openmpi/"), "{r}");
    assert_ends(&r, "would install", "nothing");
    assert!(
        line(&r, "MPICH").contains("mpiexec.mpich, mpicc.mpich"),
        "{r}"
    );
    assert_ends(&r, "MPICH parallel HDF5", "x86_64-linux-gnu/hdf5/mpich");
    assert_ends(&r, "would install for MPICH", "nothing");
}

/// `./run test-mpich` on an OpenMPI machine installs Debian's MPICH and its HDF5, nothing of
/// OpenMPI's.
#[test]
fn test_mpich_on_an_openmpi_machine_installs_mpich() {
    let root = openmpi_default_tree("openmpi-only");
    let r = dry_run_with(&root, &["--mpich"]);
    assert_ends(&r, "MPI", "(openmpi)");
    assert_ends(&r, "would install", "nothing");
    assert_ends(&r, "MPICH", "missing");
    assert_ends(&r, "would install for MPICH", "mpich libhdf5-mpich-dev");
}

/// MPICH as the default (`mpirun` -> `mpirun.mpich` -> `mpiexec.hydra`) with only OpenMPI's HDF5
/// installed: that HDF5 is not the one to link, so the MPICH build is to be installed.
#[test]
fn the_default_mpich_needs_its_own_hdf5() {
    let root = openmpi_default_tree("mpich-default");
    fs::remove_file(root.join("usr/bin/mpirun")).unwrap();
    add_mpich_beside(&root);
    symlink(&root, "usr/bin/mpirun.mpich", "mpiexec.hydra");
    symlink(&root, "usr/bin/mpirun", "mpirun.mpich");
    let r = dry_run(&root);
    assert_ends(&r, "MPI", "(mpich)");
    assert!(line(&r, "parallel HDF5").contains("hdf5/mpich/"), "{r}");
    fs::remove_file(root.join("usr/lib/x86_64-linux-gnu/hdf5/mpich/libhdf5.so")).unwrap();
    let r = dry_run(&root);
    assert_ends(&r, "parallel HDF5", "missing");
    assert_ends(&r, "would install", "libhdf5-mpich-dev");
}

fn tempdir(name: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!("blastsph-deps-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&p);
    fs::create_dir_all(&p).unwrap();
    p
}
