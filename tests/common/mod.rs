//! What the integration tests that start MPI programs share: an `mpirun` command with the
//! settings every such run needs, and a bounded wait for it.

// Each test file uses only some of these helpers.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::process::{Child, Command, ExitStatus};
use std::time::{Duration, Instant};

/// A fresh scratch folder `blastsph-NAME-PID` and the text of configs/tiny.toml with its
/// materials path made absolute, so a copy of it can be written anywhere.
pub fn tiny_in_scratch(name: &str) -> (std::path::PathBuf, String) {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("blastsph-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let materials = repo.join("configs/materials.toml");
    let text = std::fs::read_to_string(repo.join("configs/tiny.toml"))
        .unwrap()
        .replace(
            "\"materials.toml\"",
            &format!("{:?}", materials.to_str().unwrap()),
        );
    (dir, text)
}

/// Write `text` as `dir/name` and lay it out with `blastsph generate` on 2 ranks into
/// `dir/layout.h5`; returns (config, layout).
pub fn config_and_layout(
    dir: &std::path::Path,
    name: &str,
    text: &str,
    limit: Duration,
) -> (std::path::PathBuf, std::path::PathBuf) {
    let config = dir.join(name);
    std::fs::write(&config, text).unwrap();
    let layout = dir.join("layout.h5");
    let mut cmd = blastsph(2);
    cmd.args(["generate", config.to_str().unwrap(), "--quiet", "-o"])
        .arg(&layout);
    run(&mut cmd, "generate on 2 ranks", limit);
    (config, layout)
}

/// Whether this test executable (and so `blastsph`, built with it) is linked with MPICH (its
/// library version string names it); else it is Open MPI. MPI_Get_library_version may be called
/// before MPI_Init.
pub fn linked_with_mpich() -> bool {
    static MPICH: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *MPICH.get_or_init(|| mpi::environment::library_version().is_ok_and(|v| v.contains("MPICH")))
}

/// The launcher of the MPI this executable is linked with: `BLASTSPH_MPIEXEC` if set (a
/// command, split at spaces, e.g. `srun`), else that MPI's Debian name when it is on PATH
/// (`mpiexec.mpich`, `mpirun.openmpi`: both MPIs can be installed side by side), else `mpiexec`
/// (MPICH) or `mpirun` (Open MPI). A launcher of the other MPI would start N singletons.
pub fn launcher() -> Vec<String> {
    if let Some(cmd) = std::env::var("BLASTSPH_MPIEXEC")
        .ok()
        .filter(|c| !c.trim().is_empty())
    {
        return cmd.split_whitespace().map(String::from).collect();
    }
    let (debian, plain) = if linked_with_mpich() {
        ("mpiexec.mpich", "mpiexec")
    } else {
        ("mpirun.openmpi", "mpirun")
    };
    let on_path = |name: &str| {
        std::env::var_os("PATH")
            .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(name).is_file()))
    };
    vec![if on_path(debian) { debian } else { plain }.to_string()]
}

/// `LAUNCHER -n RANKS PROGRAM` with one rayon thread per rank (the test machines have few
/// cores; results do not depend on the thread count). Open MPI is allowed to run as root and
/// to start more ranks than cores by environment variables, not by its `--oversubscribe` flag,
/// which MPICH's Hydra refuses (Hydra needs neither; the variables are harmless there).
pub fn mpirun(ranks: usize, program: impl AsRef<OsStr>) -> Command {
    let launcher = launcher();
    let mut cmd = Command::new(&launcher[0]);
    cmd.args(&launcher[1..])
        .args(["-n", &ranks.to_string()])
        .arg(program)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_rmaps_base_oversubscribe", "1")
        .env("RAYON_NUM_THREADS", "1");
    cmd
}

/// The `blastsph` binary under mpirun on `ranks` ranks.
pub fn blastsph(ranks: usize) -> Command {
    mpirun(ranks, env!("CARGO_BIN_EXE_blastsph"))
}

/// Set in the environment of an `mpi_child` started by [`mpi_child`].
pub const CHILD_ENV: &str = "BLASTSPH_MPI_CHILD";

/// This very test executable under mpirun, running only its `#[ignore]`d `mpi_child` test
/// (the test file's MPI program).
pub fn mpi_child(ranks: usize) -> Command {
    let mut cmd = mpirun(ranks, std::env::current_exe().unwrap());
    cmd.args(["--ignored", "--exact", "mpi_child", "--test-threads=1"])
        .env(CHILD_ENV, "1");
    cmd
}

/// Whether this process is an `mpi_child` started by its outer test. Run on its own (by
/// `cargo test -- --include-ignored`) the child test returns at once: its outer test runs it.
pub fn started_as_mpi_child() -> bool {
    let child = std::env::var_os(CHILD_ENV).is_some();
    if !child {
        eprintln!("mpi_child: nothing to do outside mpirun (its outer test starts it)");
    }
    child
}

/// Wait for `child`; kill it and panic, naming `what`, if it is still running after `limit`
/// (so a hung MPI run cannot hang the test suite).
pub fn wait_bounded(child: &mut Child, what: &str, limit: Duration) -> ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if start.elapsed() > limit {
            child.kill().unwrap();
            child.wait().ok();
            panic!("{what} did not finish in {} s", limit.as_secs());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Run `cmd` to its end; panics, naming `what`, if it fails or is still running after
/// `limit` (then it is killed, so a hung MPI run cannot hang the test suite).
pub fn run(cmd: &mut Command, what: &str, limit: Duration) {
    let mut child = cmd.spawn().expect("mpirun not found");
    let status = wait_bounded(&mut child, what, limit);
    assert!(status.success(), "{what} failed: {status}");
}

/// [`run`], returning what the command printed on stdout.
pub fn run_output(cmd: &mut Command, what: &str, limit: Duration) -> String {
    use std::io::Read;
    let mut child = cmd
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("mpirun not found");
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        stdout.read_to_string(&mut text).ok();
        text
    });
    let status = wait_bounded(&mut child, what, limit);
    let text = reader.join().unwrap();
    assert!(status.success(), "{what} failed: {status}\n{text}");
    text
}

/// Run `cmd` to its end (killed after `limit`, then a panic naming `what`); returns whether it
/// succeeded and its stdout and stderr together.
pub fn run_capture(cmd: &mut Command, what: &str, limit: Duration) -> (bool, String) {
    use std::io::Read;
    let mut child = cmd
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("cannot start the command");
    let readers = [
        Box::new(child.stdout.take().unwrap()) as Box<dyn Read + Send>,
        Box::new(child.stderr.take().unwrap()),
    ]
    .map(|mut pipe| {
        std::thread::spawn(move || {
            let mut text = String::new();
            pipe.read_to_string(&mut text).ok();
            text
        })
    });
    let status = wait_bounded(&mut child, what, limit);
    let [out, err] = readers.map(|r| r.join().unwrap());
    (status.success(), out + &err)
}
