//! The C ABI from the outside: the committed header is what cbindgen generates and compiles
//! cleanly as C99 and C++17; the C test harness (`tests/c/`) and the examples (`c_examples/`)
//! are compiled with the `cc` crate against the header and the library built by this very
//! `cargo test`, run, and must report no failure; the C uniaxial-stress driver reproduces the
//! Rust driver's peak stress.
//!
//! The library artifacts come from `target/<profile>/deps/`, where cargo writes the cdylib
//! and staticlib of the crate whenever it builds the library for an integration test (the
//! copies in `target/<profile>/` are only refreshed by `cargo build`). If they are missing
//! (the test binary was run by hand after a clean), the test builds them with `cargo build
//! --lib` for the same profile and target directory.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use tonge_ramesh::driver::{run_point, DriverOptions, Path as LoadPath};
use tonge_ramesh::{Material, Params, Reliability, StepInfo, UpdateError};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `target/<profile>` and the directory holding fresh library artifacts.
struct Artifacts {
    lib_dir: PathBuf,
    work: PathBuf,
}

fn artifacts() -> &'static Artifacts {
    static A: OnceLock<Artifacts> = OnceLock::new();
    A.get_or_init(|| {
        let exe = std::env::current_exe().expect("test executable path");
        let deps = exe.parent().expect("deps dir").to_path_buf();
        let profile_dir = deps.parent().expect("profile dir").to_path_buf();
        let have = |d: &Path| {
            d.join("libtonge_ramesh.so").exists() && d.join("libtonge_ramesh.a").exists()
        };
        let lib_dir = if have(&deps) {
            deps
        } else {
            let profile = profile_dir
                .file_name()
                .unwrap()
                .to_str()
                .unwrap()
                .to_owned();
            let target_dir = profile_dir.parent().unwrap();
            let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
            cmd.args(["build", "--lib", "--manifest-path"])
                .arg(root().join("Cargo.toml"))
                .arg("--target-dir")
                .arg(target_dir);
            match profile.as_str() {
                "debug" => {}
                "release" => {
                    cmd.arg("--release");
                }
                p => {
                    cmd.args(["--profile", p]);
                }
            }
            let st = cmd.status().expect("run cargo build --lib");
            assert!(st.success(), "cargo build --lib failed");
            assert!(
                have(&profile_dir),
                "no libtonge_ramesh.{{so,a}} in {profile_dir:?}"
            );
            profile_dir.clone()
        };
        let work = profile_dir.join("c_abi");
        std::fs::create_dir_all(&work).unwrap();
        Artifacts { lib_dir, work }
    })
}

fn host_triple() -> String {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(rustc).arg("-vV").output().expect("rustc -vV");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: ").map(str::to_owned))
        .expect("host triple")
}

/// A C or C++ compiler configured by the `cc` crate for the host.
fn compiler(cpp: bool) -> cc::Build {
    let triple = host_triple();
    let mut b = cc::Build::new();
    b.cargo_metadata(false)
        .cargo_warnings(false)
        .target(&triple)
        .host(&triple)
        .opt_level(2)
        .debug(false)
        .cpp(cpp)
        .out_dir(&artifacts().work)
        .include(root().join("include"));
    b
}

fn run_checked(mut cmd: Command, what: &str) -> Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot run: {e}"));
    if !out.status.success() {
        panic!(
            "{what} failed ({}):\n--- stdout\n{}\n--- stderr\n{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    out
}

/// How an executable links the library.
#[derive(Clone, Copy)]
enum Link {
    /// Against `libtonge_ramesh.so`, found at run time through an rpath.
    Shared,
    /// Against `libtonge_ramesh.a` plus the system libraries Rust's std needs.
    Static,
}

fn link_args(link: Link) -> Vec<String> {
    let dir = artifacts().lib_dir.display().to_string();
    match link {
        Link::Shared => vec![
            format!("-L{dir}"),
            "-ltonge_ramesh".into(),
            format!("-Wl,-rpath,{dir}"),
            // DT_RPATH, not DT_RUNPATH: the rpath then wins over an LD_LIBRARY_PATH (cargo
            // test sets one that lists target/<profile>, where a stale copy may sit).
            "-Wl,--disable-new-dtags".into(),
            "-lm".into(),
            "-lpthread".into(),
        ],
        Link::Static => vec![
            format!("{dir}/libtonge_ramesh.a"),
            "-lgcc_s".into(),
            "-lutil".into(),
            "-lrt".into(),
            "-lpthread".into(),
            "-lm".into(),
            "-ldl".into(),
            "-lc".into(),
        ],
    }
}

/// Compiles C sources into an executable named `name`.
fn build_c(name: &str, sources: &[PathBuf], link: Link) -> PathBuf {
    let exe = artifacts().work.join(name);
    let mut b = compiler(false);
    b.std("c99")
        .flag("-Wall")
        .flag("-Wextra")
        .flag("-Werror")
        .flag("-pedantic");
    let mut cmd = b.get_compiler().to_command();
    cmd.args(sources).arg("-o").arg(&exe).args(link_args(link));
    run_checked(cmd, &format!("compiling {name}"));
    exe
}

/// A command for a built executable, with the dynamic loader's search path cleared so that
/// it loads the library it was linked against.
fn program(exe: &Path) -> Command {
    let mut cmd = Command::new(exe);
    cmd.env_remove("LD_LIBRARY_PATH");
    cmd
}

fn stdout_of(exe: &Path, what: &str) -> String {
    let out = run_checked(program(exe), what);
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The numbers printed on every `key = a b ...` line.
fn values(out: &str, key: &str) -> Vec<Vec<f64>> {
    out.lines()
        .filter_map(|l| l.strip_prefix(key).and_then(|r| r.trim().strip_prefix('=')))
        .map(|r| r.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// The value printed on a `key = value` line.
fn value(out: &str, key: &str) -> f64 {
    out.lines()
        .find_map(|l| l.strip_prefix(key).and_then(|r| r.trim().strip_prefix('=')))
        .unwrap_or_else(|| panic!("no `{key} = ...` line in:\n{out}"))
        .trim()
        .parse()
        .unwrap()
}

fn generated_header() -> Vec<u8> {
    let config = cbindgen::Config::from_file(root().join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(root().join("src/ffi/capi.rs"))
        .with_src(root().join("src/ffi/umat.rs"))
        .generate()
        .expect("cbindgen generates the header");
    let mut out = Vec::new();
    bindings.write(&mut out);
    out
}

/// The committed header is what cbindgen generates. `TR_BLESS_HEADER=1` rewrites it and the
/// test still fails, saying so: a blessed run is never a passing run, so a CI that happens to
/// set the variable cannot turn a stale header into a pass.
#[test]
fn header_is_what_cbindgen_generates() {
    let path = root().join("include/tonge_ramesh.h");
    let fresh = generated_header();
    let committed = std::fs::read(&path).unwrap_or_default();
    if std::env::var_os("TR_BLESS_HEADER").is_some() {
        if committed != fresh {
            std::fs::write(&path, &fresh).unwrap();
        }
        panic!(
            "TR_BLESS_HEADER is set: include/tonge_ramesh.h {}; unset TR_BLESS_HEADER and \
             rerun to check it (this run does not count as a pass)",
            if committed == fresh {
                "was already up to date"
            } else {
                "was stale and has been rewritten"
            }
        );
    }
    assert!(
        committed == fresh,
        "include/tonge_ramesh.h is stale: regenerate it with \
         `TR_BLESS_HEADER=1 cargo test --test c_abi header` (that run fails on purpose), \
         then rerun without the variable and commit the header"
    );
}

fn check_header_compiles(cpp: bool) {
    let (name, std, src) = if cpp {
        ("header_check.cpp", "c++17", "#include \"tonge_ramesh.h\"\nint main() { return tr_abi_version() == TR_ABI_VERSION ? 0 : 1; }\n")
    } else {
        ("header_check.c", "c99", "#include \"tonge_ramesh.h\"\nint main(void) { return tr_abi_version() == TR_ABI_VERSION ? 0 : 1; }\n")
    };
    let file = artifacts().work.join(name);
    std::fs::write(&file, src).unwrap();
    let mut b = compiler(cpp);
    b.std(std)
        .flag("-Wall")
        .flag("-Wextra")
        .flag("-Werror")
        .flag("-pedantic");
    let mut cmd = b.get_compiler().to_command();
    cmd.arg("-fsyntax-only").arg(&file);
    run_checked(cmd, &format!("compiling the header as {std}"));
}

#[test]
fn header_compiles_as_c99_with_all_warnings() {
    check_header_compiles(false);
}

#[test]
fn header_compiles_as_cpp17_with_all_warnings() {
    check_header_compiles(true);
}

/// The uniaxial-stress settings shared by the C driver and the Rust reference (the harness
/// hard-codes the same numbers: rate 1/s, increments of 2e-5, up to 5 %, stop at half the
/// peak).
fn uniaxial_options() -> DriverOptions {
    DriverOptions {
        rate: 1.0,
        strain_increment: 2e-5,
        max_strain: 0.05,
        stop_fraction: 0.5,
        ..DriverOptions::default()
    }
}

/// Basalt in uniaxial stress from `tonge_ramesh::driver::run_point` with the settings of
/// the C driver.
fn driver_uniaxial() -> tonge_ramesh::driver::PointResult {
    let m = Material::new(Params::preset("basalt").unwrap()).unwrap();
    run_point(&m, &LoadPath::UniaxialStress, &uniaxial_options())
        .unwrap_or_else(|e| panic!("run_point failed: {e}"))
}

/// One step of the reference loop: the lateral strain with zero lateral stress (bracket by
/// doubling steps, then Illinois regula falsi, as the C driver), with the end state in
/// `trial`, the deformation gradient, the stress and the report.
fn lateral_solve(
    m: &Material,
    dt: f64,
    f_n: &[f64; 9],
    state: &[f64],
    trial: &mut [f64],
    axial: f64,
    guess: f64,
) -> Result<(f64, [f64; 9], [f64; 6], StepInfo), UpdateError> {
    let diag = |a: f64, l: f64| [a.exp(), 0.0, 0.0, 0.0, l.exp(), 0.0, 0.0, 0.0, l.exp()];
    let eval = |l: f64, trial: &mut [f64]| {
        trial.copy_from_slice(state);
        let mut s = [0.0; 6];
        let f = diag(axial, l);
        m.update(dt, f_n, &f, &mut s, trial).map(|i| (f, s, i))
    };
    let tol = |s: &[f64; 6]| 1e-9 * s[0].abs().max(1e6);
    let mut a = guess;
    let mut out = eval(a, trial)?;
    let mut fa = out.1[1];
    let mut c = a;
    if fa.abs() > tol(&out.1) {
        let dir = if fa > 0.0 { -1.0 } else { 1.0 };
        let mut step = 1e-7;
        let (mut b, mut fb);
        let mut it = 0;
        loop {
            b = a + dir * step;
            out = eval(b, trial)?;
            fb = out.1[1];
            c = b;
            if fb == 0.0 || (fb > 0.0) != (fa > 0.0) {
                break;
            }
            if it == 20 {
                return Err(UpdateError {
                    kind: tonge_ramesh::UpdateErrorKind::Integration,
                    message: "no lateral strain within 0.2 of the guess zeroes sigma22".into(),
                    pnewdt: 0.5,
                });
            }
            (a, fa) = (b, fb);
            step *= 2.0;
            it += 1;
        }
        let mut fc = fb;
        let mut side = 0;
        for _ in 0..200 {
            if fc.abs() <= tol(&out.1) || (b - a).abs() <= 1e-15 {
                break;
            }
            c = (a * fb - b * fa) / (fb - fa);
            out = eval(c, trial)?;
            fc = out.1[1];
            if (fc > 0.0) == (fb > 0.0) {
                (b, fb) = (c, fc);
                if side == -1 {
                    fa /= 2.0;
                }
                side = -1;
            } else {
                (a, fa) = (c, fc);
                if side == 1 {
                    fb /= 2.0;
                }
                side = 1;
            }
        }
    }
    Ok((c, out.0, out.1, out.2))
}

fn reference_uniaxial_peak(m: &Material, o: &DriverOptions) -> f64 {
    let dt = o.strain_increment / o.rate;
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let mut trial = state.clone();
    let i_failed = m.layout().failed;
    let (mut f_n, mut t, mut lat, mut lat_prev) =
        (tonge_ramesh::tensor::IDENTITY, 0.0, 0.0f64, 0.0f64);
    let (mut level, mut done, mut step) = (0u32, 0u32, 0usize);
    let steps = (o.max_strain / o.strain_increment).ceil() as usize;
    let mut peak: f64 = 0.0;
    while step < steps {
        let pieces = 1u32 << level;
        let h = dt / pieces as f64;
        let axial = -o.rate * (t + h);
        let (b, f, s, info) = match lateral_solve(
            m,
            h,
            &f_n,
            &state,
            &mut trial,
            axial,
            lat + (lat - lat_prev),
        ) {
            Ok(v) => v,
            Err(_) if level < 20 => {
                level += 1;
                done *= 2;
                continue;
            }
            Err(e) => panic!("reference loop: {e}"),
        };
        if info.reliability == Reliability::Unreliable && level < 20 {
            let cut = (1.0 / info.pnewdt.max(0.1)).log2().ceil().max(1.0) as u32;
            level += cut;
            done <<= cut;
            continue;
        }
        state.copy_from_slice(&trial);
        (f_n, lat_prev, lat, t) = (f, lat, b, t + h);
        done += 1;
        if done == pieces {
            (step, level, done) = (step + 1, 0, 0);
        } else if done % 2 == 0 && level > 0 {
            level -= 1;
            done /= 2;
        }
        peak = peak.max(-s[0]);
        if i_failed.is_some_and(|i| state[i] != 0.0) || -s[0] < o.stop_fraction * peak {
            break;
        }
    }
    peak
}

#[test]
fn c_harness_passes_and_reproduces_the_rust_driver() {
    let dir = root().join("tests/c");
    let exe = build_c("tr_harness", &[dir.join("harness.c")], Link::Shared);
    let out = run_checked(program(&exe), "the C harness");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    print!("{text}");
    let last = text
        .lines()
        .rev()
        .find(|l| l.contains(" passed, "))
        .expect("summary line");
    let nums: Vec<usize> = last
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect();
    assert_eq!(nums.len(), 2, "summary `{last}`");
    assert!(nums[0] > 100 && nums[1] == 0, "C harness: {last}");

    // The harness makes more umat_/vumat_ errors than the message budget: exactly the budget
    // reaches stderr, then one line says that further messages are suppressed.
    let err = String::from_utf8_lossy(&out.stderr);
    let messages = err
        .lines()
        .filter(|l| l.starts_with("tonge_ramesh umat_") || l.starts_with("tonge_ramesh vumat_"))
        .count();
    let notices: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("further messages are suppressed"))
        .collect();
    assert_eq!(
        (messages, notices.len()),
        (tonge_ramesh::umat::TR_UMAT_MAX_MESSAGES, 1),
        "stderr of the harness:\n{err}"
    );

    // The C driver and the same algorithm in Rust over the Rust API: the ABI adds nothing.
    let c_peak = value(&text, "uniaxial_peak_pa");
    let m = Material::new(Params::preset("basalt").unwrap()).unwrap();
    let rust_peak = reference_uniaxial_peak(&m, &uniaxial_options());
    println!(
        "uniaxial-stress peak: C driver {c_peak:.9e} Pa, same loop in Rust {rust_peak:.9e} Pa"
    );
    assert!(
        (c_peak / rust_peak - 1.0).abs() < 1e-9,
        "C driver peak {c_peak:e} Pa differs from the same loop in Rust, {rust_peak:e} Pa"
    );
    // The library's own driver. Up to 0.5 % strain the curves agree closely. Near the peak
    // one increment's damage jumps with the lateral strain (MODEL_SPEC 23.5: long wings run
    // away inside one increment; the lateral stress changes by ~2 % of the axial between
    // lateral strains 1e-15 apart), no lateral strain zeroes it, and each driver steps over
    // the jump in its own way (this one closes a bracket on it, run_point accepts its best
    // Newton iterate), so the peaks agree to several per cent, not to round-off.
    let r = driver_uniaxial();
    // The curves up to 0.5 % strain, where damage grows but no increment jumps yet.
    let curve: Vec<(f64, f64)> = r.curve.iter().map(|p| (-p.strain, -p.stress[0])).collect();
    let at = |e: f64| {
        let i = curve.iter().position(|p| p.0 >= e)?;
        let (a, b) = (curve[i.checked_sub(1)?], curve[i]);
        Some(a.1 + (b.1 - a.1) * (e - a.0) / (b.0 - a.0))
    };
    let (mut worst, mut compared): (f64, usize) = (0.0, 0);
    for (e, s) in values(&text, "uniaxial_curve").iter().map(|v| (v[0], v[1])) {
        if e <= 5e-3 {
            if let Some(d) = at(e) {
                worst = worst.max((s / d - 1.0).abs());
                compared += 1;
            }
        }
    }
    // The harness prints every 10th step of 2e-5: 25 points up to 0.5 %; a comparison
    // over none would pass with worst = 0.
    assert!(
        compared >= 20,
        "only {compared} points of the C curve compared"
    );
    let driver_peak = r.peak_stress_pa;
    let rel = (c_peak / driver_peak - 1.0).abs();
    println!(
        "uniaxial-stress: driver::run_point peak {driver_peak:.9e} Pa (relative difference {rel:.2e}); \
         curves to 0.5 % strain within {worst:.2e}"
    );
    // Both drivers take the same increments; they differ by their lateral solves
    // (run_point stops Newton at 1e-7 of the largest stress, the C driver at 1e-9), and a
    // lateral residual moves σ11 by about ν/(1 − ν) of itself, a little more once
    // damage grows: 1e-6, ten times run_point's tolerance.
    assert!(
        worst < 1e-6,
        "C driver curve differs from driver::run_point by {worst:e}"
    );
    assert!(
        rel < 0.1,
        "C driver peak {c_peak:e} Pa differs from driver::run_point {driver_peak:e} Pa by {rel:e}"
    );
}

/// Uniaxial strain of basalt at 0.1 % compression, F = diag(0.999, 1, 1), as the examples
/// print it (`key = value`, 10 significant digits). Below any damage threshold (§23.3).
/// Tolerances:
/// - σ11 and σ22 against MODEL_SPEC §23.3's −8.9481254e7 and −3.1413506e7 Pa: 1e-7, the
///   spec's 8 printed digits. The spec states them at θ0 = θ_init = 298 K; the preset has
///   295 K, and with θ_init = θ0 the pressure depends on η alone (§23.1), so they hold here;
/// - every quantity against `common::undamaged` (closed form plus the isentrope by RK4):
///   stress 1e-9 (the 10 printed digits), temperature θ_init e^{Γ0 η} 1e-9 (printing),
///   stored energy, wave speed and the frozen-state tangent 1e-8 (printing plus the EOS
///   table's accuracy in E).
///
/// Returns the undamaged point.
fn check_elastic_uniaxial_strain(out: &str) -> common::Undamaged {
    let p = Params::preset("basalt").unwrap();
    let x = common::undamaged(&p, &tonge_ramesh::tensor::diag(0.999, 1.0, 1.0));
    let close = |what: &str, got: f64, want: f64, tol: f64| {
        assert!(
            (got / want - 1.0).abs() <= tol,
            "{what} = {got:.10e}, expected {want:.10e} (tolerance {tol:e})\n{out}"
        );
    };
    let (s11, s22) = (value(out, "sigma11_pa"), value(out, "sigma22_pa"));
    close("sigma11 (MODEL_SPEC 23.3)", s11, -8.9481254e7, 1e-7);
    close("sigma22 (MODEL_SPEC 23.3)", s22, -3.1413506e7, 1e-7);
    close("sigma11", s11, x.stress[0], 1e-9);
    close("sigma22", s22, x.stress[1], 1e-9);
    close(
        "temperature",
        value(out, "temperature_k"),
        x.temperature,
        1e-9,
    );
    x
}

#[test]
fn c_example_single_point_driver_runs() {
    let exe = build_c(
        "single_point",
        &[root().join("c_examples/single_point.c")],
        Link::Static,
    );
    let out = stdout_of(&exe, "c_examples/single_point");
    print!("{out}");
    let x = check_elastic_uniaxial_strain(&out);
    let c = value(&out, "wave_speed_m_s");
    assert!(
        (c / x.wave_speed - 1.0).abs() <= 1e-8,
        "wave speed {c:e} vs {:e} (§23.7)",
        x.wave_speed
    );
    assert_eq!(value(&out, "damage"), 0.0);
    // The ramp's lateral stretch uses basalt's nu0 = (3 K0 - 2 G0)/(2 (3 K0 + G0)) with
    // K0 = 2874 * 4200^2 Pa and G0 = 29 GPa: 9.409208e10 / 3.6218416e11 = 0.2597907.
    assert!((value(&out, "poisson_ratio") - 0.2597907).abs() < 1e-6);
    // As its header says, the wings grow on that path (uniaxial strain grows none, §23.3):
    // the last row's damage (fourth column) is positive and below the failure value.
    let last = out.lines().last().unwrap();
    let d: f64 = last.split_whitespace().nth(3).unwrap().parse().unwrap();
    assert!(
        d > 0.0 && d < 0.2895,
        "damage at the end of the ramp: {last}"
    );
}

/// Fails, naming the tool and the skip variable, when `prog` is not installed, unless
/// `skip_var=1` is set: then it prints that the check was skipped and returns `None`.
/// `scripts/test` installs every tool, so a run there never skips.
fn required_tool(prog: &str, package: &str, skip_var: &str, what: &str) -> Option<PathBuf> {
    match which(prog) {
        Ok(p) => Some(p),
        Err(()) if std::env::var(skip_var).as_deref() == Ok("1") => {
            println!("SKIPPED ({skip_var}=1): {prog} is not installed; {what} was not checked");
            None
        }
        Err(()) => panic!(
            "{prog} is not installed, so {what} cannot be checked: install it \
             (apt-get install {package}; scripts/test does) or set {skip_var}=1 to skip \
             this check explicitly"
        ),
    }
}

/// gfortran, for `what` ([`required_tool`]; `TR_SKIP_FORTRAN=1` skips without it).
fn gfortran(what: &str) -> Option<PathBuf> {
    required_tool("gfortran", "gfortran", "TR_SKIP_FORTRAN", what)
}

#[test]
fn fortran_umat_example_runs() {
    let Some(gf) = gfortran("the Fortran umat_ example") else {
        return;
    };
    let exe = artifacts().work.join("umat_driver");
    let mut cmd = Command::new(gf);
    cmd.arg("-std=f2008")
        .arg("-Wall")
        .arg(root().join("c_examples/umat_driver.f90"))
        .arg("-o")
        .arg(&exe)
        .args(link_args(Link::Shared));
    run_checked(cmd, "compiling c_examples/umat_driver.f90");
    let out = stdout_of(&exe, "c_examples/umat_driver");
    print!("{out}");
    // Same uniaxial strain as the C example. DDSDDE (tangent = 0) is the isotropic stiffness
    // of the frozen state: K = J K_t, G = G0 (tr b̄/3)/J, by central differences of step
    // 1e-6 (truncation 1e-12, round-off about 2e-10 of K), printed to 10 digits: 1e-8.
    // TEMP is θ_init e^{Γ0 η} and SSE = W/ρ0 (§22.3 g).
    let x = check_elastic_uniaxial_strain(&out);
    let (k, g) = x.tangent_moduli;
    for (key, want) in [
        ("ddsdde11_pa", k + 4.0 * g / 3.0),
        ("ddsdde44_pa", g),
        ("sse_j_kg", x.stored_energy),
    ] {
        let got = value(&out, key);
        assert!(
            (got / want - 1.0).abs() <= 1e-8,
            "{key} = {got:.10e}, expected {want:.10e}"
        );
    }
}

fn which(prog: &str) -> Result<PathBuf, ()> {
    let path = std::env::var_os("PATH").ok_or(())?;
    std::env::split_paths(&path)
        .map(|d| d.join(prog))
        .find(|p| p.is_file())
        .ok_or(())
}

/// Runs `pkg-config ARGS` for the library installed under `prefix`; its words.
fn pkg_config(prefix: &Path, args: &[&str]) -> Vec<String> {
    let mut cmd = Command::new("pkg-config");
    cmd.env("PKG_CONFIG_PATH", prefix.join("lib/pkgconfig"))
        .args(args)
        .arg("tonge_ramesh");
    let out = run_checked(cmd, &format!("pkg-config {args:?}"));
    String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .map(str::to_owned)
        .collect()
}

/// `scripts/install` puts the header, the libraries and `tonge_ramesh.pc` under a prefix,
/// and the examples build against that prefix with nothing but what pkg-config says: the C
/// example linked shared and static, the Fortran UMAT driver shared. A missing pkg-config or
/// gfortran fails the test unless `TR_SKIP_PKG_CONFIG=1` or `TR_SKIP_FORTRAN=1` skips that
/// part explicitly. The build lines are those of `c_examples/README.md`.
#[test]
fn installed_library_builds_the_examples_through_pkg_config() {
    if required_tool(
        "pkg-config",
        "pkg-config",
        "TR_SKIP_PKG_CONFIG",
        "the installed library",
    )
    .is_none()
    {
        return;
    }
    let prefix = artifacts().work.join("install-prefix");
    std::fs::remove_dir_all(&prefix).ok();
    let mut cmd = Command::new("bash");
    cmd.arg(root().join("scripts/install"))
        .arg("--prefix")
        .arg(&prefix)
        .arg("--from")
        .arg(&artifacts().lib_dir);
    run_checked(cmd, "scripts/install");
    for f in [
        "include/tonge_ramesh.h",
        "lib/libtonge_ramesh.so",
        "lib/libtonge_ramesh.a",
        "lib/pkgconfig/tonge_ramesh.pc",
    ] {
        assert!(
            prefix.join(f).is_file(),
            "scripts/install did not write {f}"
        );
    }
    assert_eq!(
        std::fs::read(prefix.join("include/tonge_ramesh.h")).unwrap(),
        std::fs::read(root().join("include/tonge_ramesh.h")).unwrap()
    );
    let libdir = pkg_config(&prefix, &["--variable=libdir"]).concat();
    assert_eq!(Path::new(&libdir), prefix.join("lib"));
    assert_eq!(
        pkg_config(&prefix, &["--modversion"]).concat(),
        env!("CARGO_PKG_VERSION")
    );
    let rpath = format!("-Wl,-rpath,{libdir}");
    let example = root().join("c_examples/single_point.c");

    // Shared: cc single_point.c $(pkg-config --cflags --libs tonge_ramesh) -Wl,-rpath,LIBDIR
    let exe = artifacts().work.join("single_point_pkg_config");
    let mut cmd = compiler(false).get_compiler().to_command();
    cmd.arg("-std=c99")
        .arg(&example)
        .args(pkg_config(&prefix, &["--cflags", "--libs"]))
        .arg(&rpath)
        .arg("-o")
        .arg(&exe);
    run_checked(
        cmd,
        "compiling single_point.c against the installed library",
    );
    let out = stdout_of(&exe, "single_point (pkg-config, shared)");
    check_elastic_uniaxial_strain(&out);
    // As the program ran: without cargo's LD_LIBRARY_PATH, which wins over a RUNPATH.
    let mut ldd = Command::new("ldd");
    ldd.arg(&exe).env_remove("LD_LIBRARY_PATH");
    let ldd = run_checked(ldd, "ldd single_point (pkg-config, shared)");
    let ldd = String::from_utf8_lossy(&ldd.stdout);
    assert!(
        ldd.contains(&format!("{libdir}/libtonge_ramesh.so")),
        "not linked against the installed library:\n{ldd}"
    );

    // Static: cc single_point.c $(pkg-config --cflags tonge_ramesh) LIBDIR/libtonge_ramesh.a
    //         $(pkg-config --variable=static_libs tonge_ramesh)
    let exe_static = artifacts().work.join("single_point_pkg_config_static");
    let mut cmd = compiler(false).get_compiler().to_command();
    cmd.arg("-std=c99")
        .arg(&example)
        .args(pkg_config(&prefix, &["--cflags"]))
        .arg(prefix.join("lib/libtonge_ramesh.a"))
        .args(pkg_config(&prefix, &["--variable=static_libs"]))
        .arg("-o")
        .arg(&exe_static);
    run_checked(
        cmd,
        "compiling single_point.c against the installed static library",
    );
    let out_static = stdout_of(&exe_static, "single_point (pkg-config, static)");
    assert_eq!(out_static, out, "static and shared builds print the same");

    // Fortran: gfortran umat_driver.f90 $(pkg-config --libs tonge_ramesh) -Wl,-rpath,LIBDIR
    let Some(gf) = gfortran("linking the installed library from Fortran") else {
        return;
    };
    let exe_f = artifacts().work.join("umat_driver_pkg_config");
    let mut cmd = Command::new(gf);
    cmd.arg(root().join("c_examples/umat_driver.f90"))
        .args(pkg_config(&prefix, &["--libs"]))
        .arg(&rpath)
        .arg("-o")
        .arg(&exe_f);
    run_checked(
        cmd,
        "compiling umat_driver.f90 against the installed library",
    );
    let out_f = stdout_of(&exe_f, "umat_driver (pkg-config)");
    check_elastic_uniaxial_strain(&out_f);
}
