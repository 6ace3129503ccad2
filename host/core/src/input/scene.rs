//! The TOML scene format (serde, unknown keys rejected), `--set key=value` overrides on dotted
//! paths, and validation into a [`Scene`] whose errors name the key and the value.
//!
//! Every key, with its type, unit, default and allowed values, is declared in
//! [`crate::input::schema`] and documented in `docs/scene.md` (`brittle report scene`);
//! `tests/scene_schema.rs` checks that this parser accepts exactly those keys. A short scene:
//!
//! ```toml
//! [grid]
//! min = [0.0, -0.02, -0.02]      # m
//! max = [0.02, 0.02, 0.03]       # m (rounded up to whole cells)
//! cell_size = 0.002              # m
//! ppc = 8                        # particles per cell: 1, 8, 27 or 64
//! shape = "ugimp"                # or "cpgimp"
//!
//! [boundary]                     # each face "free" (default), "symmetric" or "fixed"
//! x_min = "symmetric"
//!
//! [time]
//! end = 20e-6                    # s
//! cfl = 0.3                      # dt = cfl h / max(c + |v|)
//!
//! [output]
//! every = 2e-6                   # s between VTU frames (0: first and last only)
//!
//! [viscosity]                    # artificial bulk viscosity q = rho (A1 |c D h| + A2 (D h)^2), D = tr d < 0
//! linear = 0.2
//! quadratic = 2.0
//!
//! [contact]                     # pair (penalty) contact between velocity fields, see `contact`
//! kind = "friction"              # Coulomb friction, or "no-slip" (tangential stick)
//! friction = 0.0                 # Coulomb coefficient mu
//! penalty = 1.0                  # beta of the stiffness k = beta (r_p + r_q) M_pq
//! guard_depth = 0.5              # overlap / (r_p + r_q) past which an approaching pair is stopped
//! max_omega_dt = 0.08            # time step limit omega_max dt of the contact springs
//!
//! [materials.glass]
//! preset = "pyrex"
//! damage = "interaction"
//!
//! [[bodies]]
//! name = "projectile"
//! material = "glass"
//! shape = "sphere"
//! center = [0.0, 0.0, 0.0235]
//! radius = 0.00325
//! velocity = [0.0, 0.0, -2200.0]
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::input::matspec::{self, MaterialSpec};
use crate::solver::config::SolverConfig;
pub use crate::solver::config::{ErrorPolicy, Scheme};
use crate::solver::contact::ContactLaw;
use crate::solver::grid::Face;
use crate::solver::shape::ShapeKind;
use tonge_ramesh::numfmt::plain;

/// The built-in default scene (embedded in the binary).
pub const DEFAULT_SCENE: &str = include_str!("../../../../scenes/default.toml");

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    grid: RawGrid,
    #[serde(default)]
    boundary: RawBoundary,
    time: RawTime,
    #[serde(default)]
    output: RawOutput,
    #[serde(default)]
    viscosity: RawViscosity,
    #[serde(default)]
    contact: RawContact,
    #[serde(default)]
    solver: RawSolver,
    #[serde(default)]
    loads: RawLoads,
    /// Impact measurements (`impact_spec`), read after the bodies.
    impact: Option<toml::Table>,
    materials: BTreeMap<String, toml::Table>,
    bodies: Vec<RawBody>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawGrid {
    min: [f64; 3],
    max: [f64; 3],
    cell_size: f64,
    #[serde(default = "default_ppc")]
    ppc: i64,
    #[serde(default = "default_shape")]
    shape: String,
}

fn default_ppc() -> i64 {
    8
}
fn default_shape() -> String {
    "ugimp".into()
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawBoundary {
    x_min: Option<String>,
    x_max: Option<String>,
    y_min: Option<String>,
    y_max: Option<String>,
    z_min: Option<String>,
    z_max: Option<String>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawTime {
    end: f64,
    #[serde(default = "default_cfl")]
    cfl: f64,
    max_steps: Option<i64>,
}

fn default_cfl() -> f64 {
    0.3
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    #[serde(default)]
    every: f64,
    #[serde(default = "yes")]
    vtu: bool,
    #[serde(default = "default_format")]
    format: String,
    #[serde(default = "one")]
    history_every: i64,
}

impl Default for RawOutput {
    fn default() -> Self {
        RawOutput {
            every: 0.0,
            vtu: true,
            format: default_format(),
            history_every: 1,
        }
    }
}

fn yes() -> bool {
    true
}
fn one() -> i64 {
    1
}
fn default_format() -> String {
    "base64".into()
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawViscosity {
    #[serde(default = "yes")]
    enabled: bool,
    #[serde(default = "default_a1")]
    linear: f64,
    #[serde(default = "default_a2")]
    quadratic: f64,
}

impl Default for RawViscosity {
    fn default() -> Self {
        RawViscosity {
            enabled: true,
            linear: default_a1(),
            quadratic: default_a2(),
        }
    }
}

fn default_a1() -> f64 {
    0.2
}
fn default_a2() -> f64 {
    2.0
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawContact {
    #[serde(default = "default_contact")]
    kind: String,
    #[serde(default)]
    friction: f64,
    #[serde(default = "default_penalty")]
    penalty: f64,
    #[serde(default = "default_guard_depth")]
    guard_depth: f64,
    #[serde(default = "default_max_omega_dt")]
    max_omega_dt: f64,
}

impl Default for RawContact {
    fn default() -> Self {
        RawContact {
            kind: default_contact(),
            friction: 0.0,
            penalty: default_penalty(),
            guard_depth: default_guard_depth(),
            max_omega_dt: default_max_omega_dt(),
        }
    }
}

fn default_penalty() -> f64 {
    ContactLaw::default().penalty
}
fn default_guard_depth() -> f64 {
    ContactLaw::default().guard_depth
}
fn default_max_omega_dt() -> f64 {
    ContactLaw::default().max_omega_dt
}

fn default_contact() -> String {
    "friction".into()
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawLoads {
    #[serde(default)]
    gravity: [f64; 3],
    #[serde(default)]
    gravity_ramp: f64,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawSolver {
    scheme: Option<String>,
    #[serde(default)]
    pic_fraction: f64,
    #[serde(default)]
    xpic: bool,
    on_material_error: Option<String>,
    chunk: Option<i64>,
    #[serde(default)]
    seed: i64,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawBody {
    name: Option<String>,
    material: String,
    shape: String,
    field: Option<String>,
    #[serde(default)]
    velocity: [f64; 3],
    min: Option<[f64; 3]>,
    max: Option<[f64; 3]>,
    center: Option<[f64; 3]>,
    size: Option<[f64; 3]>,
    radius: Option<f64>,
    keep: Option<String>,
}

/// A body's geometry.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// Axis-aligned box [min, max].
    Box {
        /// Lower corner \[m\].
        min: [f64; 3],
        /// Upper corner \[m\].
        max: [f64; 3],
    },
    /// Sphere.
    Sphere {
        /// Centre \[m\].
        center: [f64; 3],
        /// Radius \[m\].
        radius: f64,
    },
}

impl Geometry {
    /// Whether a point is inside.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        match self {
            Geometry::Box { min, max } => (0..3).all(|d| p[d] >= min[d] && p[d] < max[d]),
            Geometry::Sphere { center, radius } => {
                let r2: f64 = (0..3).map(|d| (p[d] - center[d]).powi(2)).sum();
                r2 < radius * radius
            }
        }
    }

    /// Bounding box.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        match self {
            Geometry::Box { min, max } => (*min, *max),
            Geometry::Sphere { center, radius } => (
                [center[0] - radius, center[1] - radius, center[2] - radius],
                [center[0] + radius, center[1] + radius, center[2] + radius],
            ),
        }
    }
}

/// A body: geometry, material, velocity field and initial velocity.
#[derive(Clone, Debug)]
pub struct Body {
    /// Name (defaults to `body<i>`).
    pub name: String,
    /// Index into [`Scene::materials`].
    pub material: usize,
    /// Index of its velocity field: bodies sharing a field are bonded.
    pub field: usize,
    /// Geometry.
    pub geometry: Geometry,
    /// Initial velocity \[m/s\].
    pub velocity: [f64; 3],
}

/// A named material of the scene.
#[derive(Clone, Debug)]
pub struct SceneMaterial {
    /// Name (the key of its `[materials.NAME]` table).
    pub name: String,
    /// Parameters and the explicitly set properties.
    pub spec: MaterialSpec,
}

/// A validated scene: the solver's configuration of the run ([`SolverConfig`], in
/// `scene.solver`: `scene.solver.cell_size`) and what only the scene layer uses (source, output, materials, bodies, measurements).
#[derive(Clone, Debug)]
pub struct Scene {
    /// Source (file path or "built-in default").
    pub source: String,
    /// Grid, step, contact, policies and names, as the solver gets them.
    pub solver: SolverConfig,
    /// Time between VTU frames \[s\] (0: first and last only).
    pub output_every: f64,
    /// Write VTU frames.
    pub vtu: bool,
    /// Base64 binary (true) or ASCII VTU.
    pub vtu_base64: bool,
    /// Steps between history rows.
    pub history_every: u64,
    /// Materials.
    pub materials: Vec<SceneMaterial>,
    /// Velocity field names.
    pub fields: Vec<String>,
    /// Bodies.
    pub bodies: Vec<Body>,
    /// Warnings found while reading (unused properties).
    pub warnings: Vec<String>,
    /// Seed of the per-particle flaw realisations (`solver.seed`): particle i of a material
    /// with `flaw_sampling` = 1 draws its flaws from `point_seed(seed, i)` with its volume.
    pub seed: u64,
    /// Impact measurements (`[impact]` table), read by the impact measurements.
    pub impact: Option<crate::input::impact_spec::ImpactSpec>,
    /// The resolved scene as TOML: the source with the `--set` overrides applied, every
    /// default written out and parameter files as absolute paths; it loads to the same scene
    /// from any folder (a run copies it into its folder as `scene.toml`).
    pub resolved: String,
}

/// The names of `materials`, comma-separated (for messages naming a missing one).
pub(crate) fn material_names(materials: &[SceneMaterial]) -> String {
    let names: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
    names.join(", ")
}

impl Scene {
    /// The values the solver needs (grid, step, contact, policies, names).
    pub fn solver_config(&self) -> SolverConfig {
        self.solver.clone()
    }
}

/// Parses a `--set` value: a TOML value (number, boolean, array, quoted string) or, failing
/// that, a bare string.
fn parse_value(text: &str) -> toml::Value {
    let wrapped = format!("v = {text}");
    match toml::from_str::<toml::Table>(&wrapped) {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(text.into())),
        Err(_) => toml::Value::String(text.into()),
    }
}

/// Applies one `key.path=value` override to a parsed TOML document. Numeric segments index
/// arrays (`bodies.0.velocity=[0,0,-1000]`); missing tables are created.
pub fn apply_set(doc: &mut toml::Table, assignment: &str) -> Result<(), String> {
    let (path, value) = assignment
        .split_once('=')
        .ok_or_else(|| format!("--set {assignment}: expected key.path=value"))?;
    let path = path.trim();
    let segs: Vec<&str> = path.split('.').collect();
    if segs.iter().any(|s| s.is_empty()) {
        return Err(format!("--set {assignment}: empty segment in key `{path}`"));
    }
    let value = parse_value(value.trim());
    let mut v = doc
        .entry(segs[0].to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    for i in 1..segs.len() {
        v = child(v, &segs[..i], segs[i]).map_err(|m| format!("--set {assignment}: {m}"))?;
    }
    *v = value;
    Ok(())
}

/// The entry `seg` of `v`, the value at the path `here`: a table's key (created as an empty
/// table when missing) or an array's index.
fn child<'a>(
    v: &'a mut toml::Value,
    here: &[&str],
    seg: &str,
) -> Result<&'a mut toml::Value, String> {
    let here = here.join(".");
    match v {
        toml::Value::Table(t) => Ok(t
            .entry(seg.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))),
        toml::Value::Array(a) => {
            let idx: usize = seg
                .parse()
                .map_err(|_| format!("`{here}` is an array; `{seg}` is not an index"))?;
            let len = a.len();
            a.get_mut(idx)
                .ok_or_else(|| format!("index {idx} out of range for `{here}` (length {len})"))
        }
        _ => Err(format!("`{here}` is a value, not a table")),
    }
}

/// Reads a scene from TOML text with `--set` overrides applied. `source` names the text in
/// messages; `base_dir` is where relative parameter files are looked up.
pub fn load(text: &str, source: &str, base_dir: &Path, sets: &[String]) -> Result<Scene, String> {
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| format!("{source}: {e}"))?;
    for s in sets {
        apply_set(&mut doc, s)?;
    }
    let mut raw: RawScene =
        serde_path_to_error::deserialize(toml::Value::Table(doc)).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner().to_string();
            let msg = inner.split("\nin `").next().unwrap_or(&inner).trim_end();
            format!("{source}: {path}: {msg}")
        })?;
    let resolved = resolved_text(&mut raw, source, base_dir, sets)?;
    let mut scene = validate(raw, source, base_dir)?;
    scene.resolved = resolved;
    Ok(scene)
}

/// The resolved scene of `raw` (read from `source` with the overrides `sets`) as TOML text:
/// every table with its defaults filled in by serde, in the order of [`RawScene`], under a
/// comment naming the source and the overrides. Relative parameter files (`file` of a
/// material table) are first made absolute against `base_dir`, in `raw` itself.
fn resolved_text(
    raw: &mut RawScene,
    source: &str,
    base_dir: &Path,
    sets: &[String],
) -> Result<String, String> {
    for table in raw.materials.values_mut() {
        if let Some(toml::Value::String(file)) = table.get_mut("file") {
            let full = base_dir.join(file.as_str());
            *file = std::fs::canonicalize(&full)
                .unwrap_or(full)
                .display()
                .to_string();
        }
    }
    // the defaults serde leaves as None, written out like every other (a face is free, the
    // scheme USL, a failed update erodes)
    let b = &mut raw.boundary;
    for f in [
        &mut b.x_min,
        &mut b.x_max,
        &mut b.y_min,
        &mut b.y_max,
        &mut b.z_min,
        &mut b.z_max,
    ] {
        f.get_or_insert_with(|| "free".into());
    }
    raw.solver.scheme.get_or_insert_with(|| "usl".into());
    raw.solver
        .on_material_error
        .get_or_insert_with(|| "erode".into());
    let body = toml::to_string(&*raw).map_err(|e| format!("{source}: {e}"))?;
    let mut head = format!("# Resolved scene of a brittle run: {source}");
    if !sets.is_empty() {
        let quoted: Vec<String> = sets
            .iter()
            .map(|s| format!("--set {}", shell_quote(s)))
            .collect();
        head += &format!(" with {}", quoted.join(" "));
    }
    head += ",\n# every scene default written out (material properties not set here come from\n# the preset or file named). `brittle run scene.toml` reruns it.\n\n";
    Ok(head + &body)
}

/// `word` quoted for a POSIX shell: as it is when it holds only characters no shell treats
/// specially, else in single quotes (a `'` inside written `'\''`).
pub fn shell_quote(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "_-+=/.,:@%".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// Reads a scene file.
pub fn load_file(path: &Path, sets: &[String]) -> Result<Scene, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read scene {}: {e}", path.display()))?;
    let dir = path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    load(&text, &path.display().to_string(), &dir, sets)
}

/// The built-in default scene with overrides.
pub fn load_default(sets: &[String]) -> Result<Scene, String> {
    load(
        DEFAULT_SCENE,
        "built-in default scene",
        Path::new("."),
        sets,
    )
}

fn finite_vec(v: &[f64; 3], key: &str) -> Result<(), String> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(format!("{key} must be finite, got {v:?}"))
    }
}

fn face(v: &Option<String>, key: &str) -> Result<Face, String> {
    keyword(
        &format!("boundary.{key}"),
        v.as_deref().unwrap_or("free"),
        &[
            (&["free"], Face::Free),
            (&["symmetric", "roller"], Face::Symmetric),
            (&["fixed"], Face::Fixed),
        ],
    )
}

/// The value of `key = "given"` among `options`, each its names (the first is the one
/// messages list) and its value; the error names the key, the value and the choices.
fn keyword<T: Copy>(key: &str, given: &str, options: &[(&[&str], T)]) -> Result<T, String> {
    if let Some((_, value)) = options.iter().find(|(names, _)| names.contains(&given)) {
        return Ok(*value);
    }
    let names: Vec<String> = options
        .iter()
        .map(|(n, _)| format!("\"{}\"", n[0]))
        .collect();
    let choices = match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        _ => names.concat(),
    };
    Err(format!("{key} = \"{given}\": expected {choices}"))
}

/// Checks a parsed scene and builds it: every error is prefixed with `source`.
fn validate(raw: RawScene, source: &str, base_dir: &Path) -> Result<Scene, String> {
    let e = |m: String| format!("{source}: {m}");
    let settings = check_settings(&raw).map_err(e)?;
    let mut warnings = solver_warnings(&raw.solver);
    let materials = read_materials(&raw.materials, base_dir, &mut warnings).map_err(e)?;
    let (bodies, fields) = read_bodies(&raw.bodies, &materials).map_err(e)?;
    let impact =
        crate::input::impact_spec::ImpactSpec::from_table(raw.impact.as_ref(), &bodies, &materials)
            .map_err(e)?;
    let solver = solver_config(&raw, &settings, &fields, &bodies, &materials);
    let seed = u64::try_from(raw.solver.seed)
        .map_err(|_| e(format!("solver.seed must be >= 0, got {}", raw.solver.seed)))?;
    let o = &raw.output;
    Ok(Scene {
        source: source.to_string(),
        solver,
        output_every: o.every,
        vtu: o.vtu,
        vtu_base64: settings.vtu_base64,
        history_every: o.history_every as u64,
        materials,
        fields,
        bodies,
        warnings,
        impact,
        seed,
        resolved: String::new(),
    })
}

/// The checked values of a scene's grid, boundary, time, output, viscosity, contact and
/// solver tables that are not copied as they are.
struct Settings {
    ncell: [usize; 3],
    per_axis: usize,
    shape: ShapeKind,
    faces: [[Face; 2]; 3],
    vtu_base64: bool,
    viscosity: Option<(f64, f64)>,
    contact: ContactLaw,
    scheme: Scheme,
    on_material_error: ErrorPolicy,
    chunk: Option<usize>,
}

/// Checks the tables before `materials`, in the order their errors are reported.
fn check_settings(raw: &RawScene) -> Result<Settings, String> {
    let ncell = grid_cells(&raw.grid)?;
    let per_axis = ppc_per_axis(raw.grid.ppc)?;
    let shape = shape_kind(&raw.grid.shape)?;
    let faces = boundary_faces(&raw.boundary)?;
    check_time(&raw.time)?;
    let vtu_base64 = check_output(&raw.output)?;
    let viscosity = check_viscosity(&raw.viscosity)?;
    let contact = contact_law(&raw.contact)?;
    let (scheme, on_material_error, chunk) = check_solver(&raw.solver)?;
    finite_vec(&raw.loads.gravity, "loads.gravity")?;
    if !(raw.loads.gravity_ramp.is_finite() && raw.loads.gravity_ramp >= 0.0) {
        return Err(format!(
            "loads.gravity_ramp must be finite and >= 0 s, got {}",
            raw.loads.gravity_ramp
        ));
    }
    Ok(Settings {
        ncell,
        per_axis,
        shape,
        faces,
        vtu_base64,
        viscosity,
        contact,
        scheme,
        on_material_error,
        chunk,
    })
}

/// The grid's cell counts per axis (extents rounded up to whole cells), checked for size.
fn grid_cells(g: &RawGrid) -> Result<[usize; 3], String> {
    finite_vec(&g.min, "grid.min")?;
    finite_vec(&g.max, "grid.max")?;
    if !(g.cell_size > 0.0 && g.cell_size.is_finite()) {
        return Err(format!(
            "grid.cell_size must be > 0, got {}",
            plain(g.cell_size)
        ));
    }
    let mut ncell = [0usize; 3];
    for d in 0..3 {
        let len = g.max[d] - g.min[d];
        if !(len > 0.0) {
            return Err(format!(
                "grid.max[{d}] = {} must be > grid.min[{d}] = {}",
                plain(g.max[d]),
                plain(g.min[d])
            ));
        }
        ncell[d] = ((len / g.cell_size) - 1e-9).ceil().max(1.0) as usize;
    }
    let nodes: f64 = ncell.iter().map(|&n| (n + 3) as f64).product();
    if nodes > 4.0e8 {
        return Err(format!(
            "grid.cell_size = {}: {} x {} x {} cells is too many (more than 4e8 nodes)",
            plain(g.cell_size),
            ncell[0],
            ncell[1],
            ncell[2]
        ));
    }
    Ok(ncell)
}

/// Particles per cell axis of `grid.ppc` (1, 8, 27 or 64 per cell).
fn ppc_per_axis(ppc: i64) -> Result<usize, String> {
    match ppc {
        1 => Ok(1),
        8 => Ok(2),
        27 => Ok(3),
        64 => Ok(4),
        n => Err(format!(
            "grid.ppc = {n}: particles per cell must be 1, 8, 27 or 64"
        )),
    }
}

/// The shape function named by `grid.shape`.
fn shape_kind(shape: &str) -> Result<ShapeKind, String> {
    keyword(
        "grid.shape",
        shape,
        &[
            (&["ugimp"], ShapeKind::Ugimp),
            (&["cpgimp"], ShapeKind::Cpgimp),
        ],
    )
}

/// The six boundary faces, [min, max] per axis, checked in x, y, z order.
fn boundary_faces(b: &RawBoundary) -> Result<[[Face; 2]; 3], String> {
    Ok([
        [face(&b.x_min, "x_min")?, face(&b.x_max, "x_max")?],
        [face(&b.y_min, "y_min")?, face(&b.y_max, "y_max")?],
        [face(&b.z_min, "z_min")?, face(&b.z_max, "z_max")?],
    ])
}

/// Checks the `[time]` table: end time, CFL number and step limit.
fn check_time(t: &RawTime) -> Result<(), String> {
    if !(t.end > 0.0 && t.end.is_finite()) {
        return Err(format!("time.end must be > 0, got {}", plain(t.end)));
    }
    if !(t.cfl > 0.0 && t.cfl <= 1.0) {
        return Err(format!("time.cfl must be in (0, 1], got {}", plain(t.cfl)));
    }
    if let Some(n) = t.max_steps {
        if n < 1 {
            return Err(format!("time.max_steps must be >= 1, got {n}"));
        }
    }
    Ok(())
}

/// Checks the `[output]` table; returns whether VTU frames are base64 (else ASCII).
fn check_output(o: &RawOutput) -> Result<bool, String> {
    if !(o.every >= 0.0 && o.every.is_finite()) {
        return Err(format!("output.every must be >= 0, got {}", plain(o.every)));
    }
    let vtu_base64 = keyword(
        "output.format",
        &o.format,
        &[(&["base64", "binary"], true), (&["ascii"], false)],
    )?;
    if o.history_every < 1 {
        return Err(format!(
            "output.history_every must be >= 1, got {}",
            o.history_every
        ));
    }
    Ok(vtu_base64)
}

/// The artificial viscosity coefficients (linear, quadratic), None when it is disabled.
fn check_viscosity(v: &RawViscosity) -> Result<Option<(f64, f64)>, String> {
    for (k, x) in [("linear", v.linear), ("quadratic", v.quadratic)] {
        if !(x >= 0.0 && x.is_finite()) {
            return Err(format!("viscosity.{k} must be >= 0, got {}", plain(x)));
        }
    }
    Ok(v.enabled.then_some((v.linear, v.quadratic)))
}

/// The contact law of the `[contact]` table (no-slip: infinite friction).
fn contact_law(c: &RawContact) -> Result<ContactLaw, String> {
    if !(c.friction >= 0.0 && c.friction.is_finite()) {
        return Err(format!(
            "contact.friction must be >= 0, got {}",
            plain(c.friction)
        ));
    }
    let friction = keyword(
        "contact.kind",
        &c.kind,
        &[(&["friction"], c.friction), (&["no-slip"], f64::INFINITY)],
    )?;
    for (k, x, lo, hi) in [
        ("penalty", c.penalty, 1e-3, 1e3),
        ("guard_depth", c.guard_depth, 0.0, 1.0),
        ("max_omega_dt", c.max_omega_dt, 1e-3, 2.0),
    ] {
        if !(x >= lo && x <= hi) {
            return Err(format!(
                "contact.{k} must be in [{}, {}], got {}",
                plain(lo),
                plain(hi),
                plain(x)
            ));
        }
    }
    Ok(ContactLaw {
        friction,
        penalty: c.penalty,
        guard_depth: c.guard_depth,
        max_omega_dt: c.max_omega_dt,
    })
}

/// Checks the `[solver]` table; returns the scheme, the material error policy and the chunk.
fn check_solver(s: &RawSolver) -> Result<(Scheme, ErrorPolicy, Option<usize>), String> {
    if !(0.0..=1.0).contains(&s.pic_fraction) {
        return Err(format!(
            "solver.pic_fraction must be in [0, 1], got {}",
            plain(s.pic_fraction)
        ));
    }
    let scheme = keyword(
        "solver.scheme",
        s.scheme.as_deref().unwrap_or("usl"),
        &[(&["usl"], Scheme::Usl), (&["musl"], Scheme::Musl)],
    )?;
    let on_material_error = keyword(
        "solver.on_material_error",
        s.on_material_error.as_deref().unwrap_or("erode"),
        &[
            (&["erode"], ErrorPolicy::Erode),
            (&["abort"], ErrorPolicy::Abort),
        ],
    )?;
    let chunk = match s.chunk {
        None => None,
        Some(n) if (16..=1 << 24).contains(&n) => Some(n as usize),
        Some(n) => return Err(format!("solver.chunk must be in [16, 16777216], got {n}")),
    };
    Ok((scheme, on_material_error, chunk))
}

/// The warnings of solver settings that have no effect.
fn solver_warnings(s: &RawSolver) -> Vec<String> {
    let mut warnings = Vec::new();
    if s.xpic && s.pic_fraction == 0.0 {
        warnings.push(
            "warning: solver.xpic = true has no effect with solver.pic_fraction = 0".to_string(),
        );
    }
    warnings
}

/// Reads the `[materials.NAME]` tables (at least one), adding their unused-key warnings.
fn read_materials(
    tables: &BTreeMap<String, toml::Table>,
    base_dir: &Path,
    warnings: &mut Vec<String>,
) -> Result<Vec<SceneMaterial>, String> {
    if tables.is_empty() {
        return Err("materials: at least one [materials.NAME] table is needed".into());
    }
    let mut materials = Vec::new();
    for (name, table) in tables {
        let path = format!("materials.{name}");
        let spec = matspec::from_table(table, &path, base_dir, true)?;
        warnings.extend(spec.unused_warnings(&path));
        materials.push(SceneMaterial {
            name: name.clone(),
            spec,
        });
    }
    Ok(materials)
}

/// Reads the `[[bodies]]` entries (at least one); returns the bodies and the field names.
fn read_bodies(
    raw: &[RawBody],
    materials: &[SceneMaterial],
) -> Result<(Vec<Body>, Vec<String>), String> {
    if raw.is_empty() {
        return Err("bodies: at least one [[bodies]] entry is needed".into());
    }
    let mut bodies = Vec::new();
    let mut fields: Vec<String> = Vec::new();
    for (i, rb) in raw.iter().enumerate() {
        bodies.push(read_body(i, rb, materials, &mut fields)?);
    }
    Ok((bodies, fields))
}

/// Reads body `i`, adding its velocity field to `fields` when it is a new one.
fn read_body(
    i: usize,
    rb: &RawBody,
    materials: &[SceneMaterial],
    fields: &mut Vec<String>,
) -> Result<Body, String> {
    let key = |k: &str| format!("bodies[{i}].{k}");
    let name = rb.name.clone().unwrap_or_else(|| format!("body{i}"));
    let material = materials
        .iter()
        .position(|m| m.name == rb.material)
        .ok_or_else(|| {
            format!(
                "{} = \"{}\": no [materials.{}] table (have: {})",
                key("material"),
                rb.material,
                rb.material,
                material_names(materials)
            )
        })?;
    finite_vec(&rb.velocity, &key("velocity"))?;
    let geometry = body_geometry(rb, &key)?;
    let fname = rb.field.clone().unwrap_or_else(|| name.clone());
    let field = field_index(fields, fname);
    Ok(Body {
        name,
        material,
        field,
        geometry,
        velocity: rb.velocity,
    })
}

/// The index of the velocity field `name`, appended to `fields` when not there yet.
fn field_index(fields: &mut Vec<String>, name: String) -> usize {
    match fields.iter().position(|f| *f == name) {
        Some(f) => f,
        None => {
            fields.push(name);
            fields.len() - 1
        }
    }
}

/// The solver's configuration from the raw tables, the checked settings and the names.
fn solver_config(
    raw: &RawScene,
    settings: &Settings,
    fields: &[String],
    bodies: &[Body],
    materials: &[SceneMaterial],
) -> SolverConfig {
    let (g, t, s) = (&raw.grid, &raw.time, &raw.solver);
    SolverConfig {
        origin: g.min,
        ncell: settings.ncell,
        cell_size: g.cell_size,
        per_axis: settings.per_axis,
        shape: settings.shape,
        faces: settings.faces,
        end_time: t.end,
        cfl: t.cfl,
        max_steps: t.max_steps.map(|n| n as u64),
        viscosity: settings.viscosity,
        contact: settings.contact,
        scheme: settings.scheme,
        pic_fraction: s.pic_fraction,
        xpic: s.xpic,
        on_material_error: settings.on_material_error,
        gravity: raw.loads.gravity,
        gravity_ramp: raw.loads.gravity_ramp,
        chunk: settings.chunk,
        fields: fields.len(),
        body_names: bodies.iter().map(|b| b.name.clone()).collect(),
        material_names: materials.iter().map(|m| m.name.clone()).collect(),
    }
}

/// The geometry of body `rb` by its shape; `key` names its keys in messages.
fn body_geometry(rb: &RawBody, key: &dyn Fn(&str) -> String) -> Result<Geometry, String> {
    let keys = BodyKeys { rb, key };
    match rb.shape.as_str() {
        "box" => box_geometry(&keys),
        "half-box" => half_box_geometry(&keys),
        "sphere" => sphere_geometry(&keys),
        s => Err(format!(
            "{} = \"{s}\": expected \"box\", \"half-box\" or \"sphere\"",
            key("shape")
        )),
    }
}

/// A point \[m\].
type Point = [f64; 3];

/// A body's geometry keys with the names they have in messages.
struct BodyKeys<'a> {
    rb: &'a RawBody,
    key: &'a dyn Fn(&str) -> String,
}

impl BodyKeys<'_> {
    /// The message name of key `k`, e.g. `bodies[0].radius`.
    fn key(&self, k: &str) -> String {
        (self.key)(k)
    }

    /// Rejects the first optional key present that the shape does not use.
    fn only(&self, used: &[&str]) -> Result<(), String> {
        let rb = self.rb;
        // The optional keys a shape may leave out, in the order their misuse is reported.
        let optional = [
            ("radius", rb.radius.is_some()),
            ("min", rb.min.is_some()),
            ("max", rb.max.is_some()),
            ("size", rb.size.is_some()),
            ("keep", rb.keep.is_some()),
        ];
        match optional
            .iter()
            .find(|(n, present)| *present && !used.contains(n))
        {
            Some((n, _)) => Err(format!(
                "{} is not used by shape = \"{}\"",
                self.key(n),
                rb.shape
            )),
            None => Ok(()),
        }
    }

    /// The value of the required vector key `n`, checked finite.
    fn need(&self, v: Option<Point>, n: &str) -> Result<Point, String> {
        let v = v.ok_or_else(|| {
            format!(
                "{} is required by shape = \"{}\"",
                self.key(n),
                self.rb.shape
            )
        })?;
        finite_vec(&v, &self.key(n))?;
        Ok(v)
    }

    /// The centre and corners of the box of `center` and `size` (every size > 0).
    fn centred(&self) -> Result<(Point, Point, Point), String> {
        let c = self.need(self.rb.center, "center")?;
        let size = self.need(self.rb.size, "size")?;
        if !size.iter().all(|&s| s > 0.0) {
            return Err(format!(
                "{} must be > 0 on every axis, got {size:?}",
                self.key("size")
            ));
        }
        let min = std::array::from_fn(|d| c[d] - size[d] / 2.0);
        let max = std::array::from_fn(|d| c[d] + size[d] / 2.0);
        Ok((c, min, max))
    }
}

/// A box of `min` and `max` or of `center` and `size`.
fn box_geometry(b: &BodyKeys) -> Result<Geometry, String> {
    b.only(&["min", "max", "size"])?;
    let rb = b.rb;
    let (min, max) = match (rb.min, rb.max, rb.center, rb.size) {
        (Some(_), Some(_), None, None) => (b.need(rb.min, "min")?, b.need(rb.max, "max")?),
        (None, None, Some(_), Some(_)) => {
            let (_, min, max) = b.centred()?;
            (min, max)
        }
        _ => {
            return Err(format!(
                "{}: a box needs either `min` and `max` or `center` and `size`",
                b.key("shape")
            ))
        }
    };
    for d in 0..3 {
        if !(max[d] > min[d]) {
            return Err(format!(
                "{}[{d}] = {} must be > {}[{d}] = {}",
                b.key("max"),
                plain(max[d]),
                b.key("min"),
                plain(min[d])
            ));
        }
    }
    Ok(Geometry::Box { min, max })
}

/// The half of the box of `center` and `size` that `keep` names.
fn half_box_geometry(b: &BodyKeys) -> Result<Geometry, String> {
    b.only(&["size", "keep"])?;
    let (c, mut min, mut max) = b.centred()?;
    let keep = b.rb.keep.as_deref().ok_or_else(|| {
        format!("{} is required by shape = \"half-box\" (\"+x\", \"-x\", \"+y\", \"-y\", \"+z\" or \"-z\")", b.key("keep"))
    })?;
    // A sign and an axis letter: "+x" keeps the half of larger x.
    let (axis, plus) = match keep.as_bytes() {
        &[sign @ (b'+' | b'-'), axis @ b'x'..=b'z'] => ((axis - b'x') as usize, sign == b'+'),
        _ => {
            return Err(format!(
                "{} = \"{keep}\": expected \"+x\", \"-x\", \"+y\", \"-y\", \"+z\" or \"-z\"",
                b.key("keep")
            ))
        }
    };
    if plus {
        min[axis] = c[axis];
    } else {
        max[axis] = c[axis];
    }
    Ok(Geometry::Box { min, max })
}

/// A sphere of `center` and `radius`.
fn sphere_geometry(b: &BodyKeys) -> Result<Geometry, String> {
    b.only(&["radius"])?;
    let c = b.need(b.rb.center, "center")?;
    let r =
        b.rb.radius
            .ok_or_else(|| format!("{} is required by shape = \"sphere\"", b.key("radius")))?;
    if !(r > 0.0 && r.is_finite()) {
        return Err(format!("{} must be > 0, got {}", b.key("radius"), plain(r)));
    }
    Ok(Geometry::Sphere {
        center: c,
        radius: r,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scene with its source names and resolved text blanked: what the run depends on.
    fn physics(scene: &Scene) -> String {
        let mut s = scene.clone();
        s.source.clear();
        s.resolved.clear();
        format!("{s:?}")
    }

    /// The resolved text without its header comment.
    fn body(resolved: &str) -> &str {
        let start = resolved.find("\n\n").expect("header then body");
        &resolved[start..]
    }

    #[test]
    fn resolved_scene_loads_to_the_same_scene() {
        let sets = [
            "grid.cell_size=0.004".to_string(),
            "materials.glass.flaw_density=1e13".to_string(),
            "bodies.2.velocity=[0, 0, -1500]".to_string(),
            "solver.pic_fraction=0.25".to_string(),
            "output.every=3e-7".to_string(),
        ];
        let a = load_default(&sets).unwrap();
        let b = load(&a.resolved, "scene.toml", Path::new("/"), &[]).unwrap();
        assert_eq!(physics(&a), physics(&b));
        // the overrides are in it as values, not only in the header
        let doc: toml::Table = toml::from_str(&a.resolved).unwrap();
        assert_eq!(doc["grid"]["cell_size"].as_float(), Some(0.004));
        assert_eq!(
            doc["materials"]["glass"]["flaw_density"].as_float(),
            Some(1e13)
        );
        assert_eq!(doc["solver"]["pic_fraction"].as_float(), Some(0.25));
        assert!(a
            .resolved
            .starts_with("# Resolved scene of a brittle run: built-in default"));
        assert!(a
            .resolved
            .contains("--set 'bodies.2.velocity=[0, 0, -1500]'"));
        // resolving again changes nothing; defaults are written out
        assert_eq!(body(&a.resolved), body(&b.resolved));
        assert!(body(&a.resolved).contains("history_every = 1"));
        assert!(body(&a.resolved).contains("guard_depth = 0.5"));
    }

    #[test]
    fn shell_quote_leaves_plain_words_and_quotes_the_rest() {
        assert_eq!(shell_quote("grid.cell_size=0.004"), "grid.cell_size=0.004");
        assert_eq!(shell_quote("/tmp/out-1"), "/tmp/out-1");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote(""), "''");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
        assert_eq!(shell_quote("[0,0,-1]"), "'[0,0,-1]'");
    }

    #[test]
    fn resolved_scene_names_parameter_files_absolutely() {
        let dir = std::env::temp_dir().join(format!("brittle-resolved-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("rock.toml"),
            "preset = \"basalt\"\nflaw_density = 2e13\n",
        )
        .unwrap();
        let text = DEFAULT_SCENE.replace(
            "[materials.rock]\npreset = \"basalt\"",
            "[materials.rock]\nfile = \"rock.toml\"",
        );
        assert_ne!(
            text, DEFAULT_SCENE,
            "the default scene's rock table changed"
        );
        let a = load(&text, "s.toml", &dir, &[]).unwrap();
        // read from another folder, the copy finds the same file
        let b = load(&a.resolved, "scene.toml", Path::new("/"), &[]).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(physics(&a), physics(&b));
        let rock = b.materials.iter().find(|m| m.name == "rock").unwrap();
        assert_eq!(rock.spec.params.get_by_name("flaw_density"), Some(2e13));
        assert!(!b.resolved.contains("\"rock.toml\""), "{}", b.resolved);
    }
}
