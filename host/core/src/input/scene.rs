//! The TOML scene format (serde, unknown keys rejected), `--set key=value` overrides on dotted
//! paths, and validation into a [`Scene`] whose errors name the key and the value.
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
//! max_omega_dt = 0.25            # time step limit omega_max dt of the contact springs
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

use serde::Deserialize;

use crate::input::matspec::{self, MaterialSpec};
use crate::solver::config::SolverConfig;
pub use crate::solver::config::{ErrorPolicy, Scheme};
use crate::solver::contact::ContactLaw;
use crate::solver::grid::Face;
use crate::solver::shape::ShapeKind;

/// The built-in default scene (embedded in the binary).
pub const DEFAULT_SCENE: &str = include_str!("../../../../scenes/default.toml");

#[derive(Debug, Deserialize)]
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
    /// Impact measurements (`impact_spec`), read after the bodies.
    impact: Option<toml::Table>,
    materials: BTreeMap<String, toml::Table>,
    bodies: Vec<RawBody>,
}

#[derive(Debug, Deserialize)]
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

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBoundary {
    x_min: Option<String>,
    x_max: Option<String>,
    y_min: Option<String>,
    y_max: Option<String>,
    z_min: Option<String>,
    z_max: Option<String>,
}

#[derive(Debug, Deserialize)]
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

#[derive(Debug, Deserialize)]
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

#[derive(Debug, Deserialize)]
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

#[derive(Debug, Deserialize)]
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

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSolver {
    scheme: Option<String>,
    #[serde(default)]
    pic_fraction: f64,
    #[serde(default)]
    xpic: bool,
    on_material_error: Option<String>,
    chunk: Option<i64>,
}

#[derive(Debug, Deserialize)]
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

/// A validated scene: the solver's configuration of the run ([`SolverConfig`], whose fields
/// read as the scene's own through `Deref`: `scene.cell_size`) and what only the scene layer
/// uses (source, output, materials, bodies, measurements).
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
    /// Impact measurements (`[impact]` table), read by the impact measurements.
    pub impact: Option<crate::input::impact_spec::ImpactSpec>,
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
    set_in_table(doc, &segs, 0, value).map_err(|m| format!("--set {assignment}: {m}"))
}

fn set_in_table(
    t: &mut toml::Table,
    segs: &[&str],
    i: usize,
    value: toml::Value,
) -> Result<(), String> {
    let seg = segs[i];
    if i + 1 == segs.len() {
        t.insert(seg.to_string(), value);
        return Ok(());
    }
    let next = t
        .entry(seg.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    set_in_value(next, segs, i + 1, value)
}

fn set_in_value(
    v: &mut toml::Value,
    segs: &[&str],
    i: usize,
    value: toml::Value,
) -> Result<(), String> {
    let here = segs[..i].join(".");
    match v {
        toml::Value::Table(t) => set_in_table(t, segs, i, value),
        toml::Value::Array(a) => {
            let seg = segs[i];
            let idx: usize = seg
                .parse()
                .map_err(|_| format!("`{here}` is an array; `{seg}` is not an index"))?;
            let len = a.len();
            let slot = a
                .get_mut(idx)
                .ok_or_else(|| format!("index {idx} out of range for `{here}` (length {len})"))?;
            if i + 1 == segs.len() {
                *slot = value;
                Ok(())
            } else {
                set_in_value(slot, segs, i + 1, value)
            }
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
    let raw: RawScene = serde_path_to_error::deserialize(toml::Value::Table(doc)).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner().to_string();
        let msg = inner.split("\nin `").next().unwrap_or(&inner).trim_end();
        format!("{source}: {path}: {msg}")
    })?;
    validate(raw, source, base_dir)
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
    match v.as_deref() {
        None | Some("free") => Ok(Face::Free),
        Some("symmetric") | Some("roller") => Ok(Face::Symmetric),
        Some("fixed") => Ok(Face::Fixed),
        Some(s) => Err(format!(
            "boundary.{key} = \"{s}\": expected \"free\", \"symmetric\" or \"fixed\""
        )),
    }
}

fn validate(raw: RawScene, source: &str, base_dir: &Path) -> Result<Scene, String> {
    let e = |m: String| format!("{source}: {m}");
    // grid
    let g = &raw.grid;
    finite_vec(&g.min, "grid.min").map_err(e)?;
    finite_vec(&g.max, "grid.max").map_err(e)?;
    if !(g.cell_size > 0.0 && g.cell_size.is_finite()) {
        return Err(e(format!(
            "grid.cell_size must be > 0, got {}",
            g.cell_size
        )));
    }
    let mut ncell = [0usize; 3];
    for d in 0..3 {
        let len = g.max[d] - g.min[d];
        if !(len > 0.0) {
            return Err(e(format!(
                "grid.max[{d}] = {} must be > grid.min[{d}] = {}",
                g.max[d], g.min[d]
            )));
        }
        ncell[d] = ((len / g.cell_size) - 1e-9).ceil().max(1.0) as usize;
    }
    let nodes: f64 = ncell.iter().map(|&n| (n + 3) as f64).product();
    if nodes > 4.0e8 {
        return Err(e(format!(
            "grid.cell_size = {}: {} x {} x {} cells is too many (more than 4e8 nodes)",
            g.cell_size, ncell[0], ncell[1], ncell[2]
        )));
    }
    let per_axis = match g.ppc {
        1 => 1,
        8 => 2,
        27 => 3,
        64 => 4,
        n => {
            return Err(e(format!(
                "grid.ppc = {n}: particles per cell must be 1, 8, 27 or 64"
            )))
        }
    };
    let shape = match g.shape.as_str() {
        "ugimp" => ShapeKind::Ugimp,
        "cpgimp" => ShapeKind::Cpgimp,
        s => {
            return Err(e(format!(
                "grid.shape = \"{s}\": expected \"ugimp\" or \"cpgimp\""
            )))
        }
    };
    let b = &raw.boundary;
    let faces = [
        [
            face(&b.x_min, "x_min").map_err(e)?,
            face(&b.x_max, "x_max").map_err(e)?,
        ],
        [
            face(&b.y_min, "y_min").map_err(e)?,
            face(&b.y_max, "y_max").map_err(e)?,
        ],
        [
            face(&b.z_min, "z_min").map_err(e)?,
            face(&b.z_max, "z_max").map_err(e)?,
        ],
    ];
    // time
    let t = &raw.time;
    if !(t.end > 0.0 && t.end.is_finite()) {
        return Err(e(format!("time.end must be > 0, got {}", t.end)));
    }
    if !(t.cfl > 0.0 && t.cfl <= 1.0) {
        return Err(e(format!("time.cfl must be in (0, 1], got {}", t.cfl)));
    }
    if let Some(n) = t.max_steps {
        if n < 1 {
            return Err(e(format!("time.max_steps must be >= 1, got {n}")));
        }
    }
    // output
    let o = &raw.output;
    if !(o.every >= 0.0 && o.every.is_finite()) {
        return Err(e(format!("output.every must be >= 0, got {}", o.every)));
    }
    let vtu_base64 = match o.format.as_str() {
        "base64" | "binary" => true,
        "ascii" => false,
        s => {
            return Err(e(format!(
                "output.format = \"{s}\": expected \"base64\" or \"ascii\""
            )))
        }
    };
    if o.history_every < 1 {
        return Err(e(format!(
            "output.history_every must be >= 1, got {}",
            o.history_every
        )));
    }
    // viscosity
    let v = &raw.viscosity;
    for (k, x) in [("linear", v.linear), ("quadratic", v.quadratic)] {
        if !(x >= 0.0 && x.is_finite()) {
            return Err(e(format!("viscosity.{k} must be >= 0, got {x}")));
        }
    }
    let viscosity = v.enabled.then_some((v.linear, v.quadratic));
    // contact
    let c = &raw.contact;
    if !(c.friction >= 0.0 && c.friction.is_finite()) {
        return Err(e(format!(
            "contact.friction must be >= 0, got {}",
            c.friction
        )));
    }
    let friction = match c.kind.as_str() {
        "friction" => c.friction,
        "no-slip" => f64::INFINITY,
        s => {
            return Err(e(format!(
                "contact.kind = \"{s}\": expected \"friction\" or \"no-slip\""
            )))
        }
    };
    for (k, x, lo, hi) in [
        ("penalty", c.penalty, 1e-3, 1e3),
        ("guard_depth", c.guard_depth, 0.0, 1.0),
        ("max_omega_dt", c.max_omega_dt, 1e-3, 2.0),
    ] {
        if !(x >= lo && x <= hi) {
            return Err(e(format!("contact.{k} must be in [{lo}, {hi}], got {x}")));
        }
    }
    let contact = ContactLaw {
        friction,
        penalty: c.penalty,
        guard_depth: c.guard_depth,
        max_omega_dt: c.max_omega_dt,
    };
    // solver
    let s = &raw.solver;
    if !(0.0..=1.0).contains(&s.pic_fraction) {
        return Err(e(format!(
            "solver.pic_fraction must be in [0, 1], got {}",
            s.pic_fraction
        )));
    }
    let scheme = match s.scheme.as_deref() {
        None | Some("usl") => Scheme::Usl,
        Some("musl") => Scheme::Musl,
        Some(x) => {
            return Err(e(format!(
                "solver.scheme = \"{x}\": expected \"usl\" or \"musl\""
            )))
        }
    };
    let on_material_error = match s.on_material_error.as_deref() {
        None | Some("erode") => ErrorPolicy::Erode,
        Some("abort") => ErrorPolicy::Abort,
        Some(x) => {
            return Err(e(format!(
                "solver.on_material_error = \"{x}\": expected \"erode\" or \"abort\""
            )))
        }
    };
    let chunk = match s.chunk {
        None => None,
        Some(n) if (16..=1 << 24).contains(&n) => Some(n as usize),
        Some(n) => {
            return Err(e(format!(
                "solver.chunk must be in [16, 16777216], got {n}"
            )))
        }
    };
    let mut warnings = Vec::new();
    if s.xpic && s.pic_fraction == 0.0 {
        warnings.push(
            "warning: solver.xpic = true has no effect with solver.pic_fraction = 0".to_string(),
        );
    }
    // materials
    if raw.materials.is_empty() {
        return Err(e(
            "materials: at least one [materials.NAME] table is needed".into(),
        ));
    }
    let mut materials = Vec::new();
    for (name, table) in &raw.materials {
        let path = format!("materials.{name}");
        let spec = matspec::from_table(table, &path, base_dir, true).map_err(e)?;
        warnings.extend(spec.unused_warnings(&path));
        materials.push(SceneMaterial {
            name: name.clone(),
            spec,
        });
    }
    // bodies
    if raw.bodies.is_empty() {
        return Err(e("bodies: at least one [[bodies]] entry is needed".into()));
    }
    let mut bodies = Vec::new();
    let mut fields: Vec<String> = Vec::new();
    for (i, rb) in raw.bodies.iter().enumerate() {
        let key = |k: &str| format!("bodies[{i}].{k}");
        let name = rb.name.clone().unwrap_or_else(|| format!("body{i}"));
        let material = materials
            .iter()
            .position(|m| m.name == rb.material)
            .ok_or_else(|| {
                e(format!(
                    "{} = \"{}\": no [materials.{}] table (have: {})",
                    key("material"),
                    rb.material,
                    rb.material,
                    material_names(&materials)
                ))
            })?;
        finite_vec(&rb.velocity, &key("velocity")).map_err(e)?;
        let geometry = body_geometry(rb, &key).map_err(e)?;
        let fname = rb.field.clone().unwrap_or_else(|| name.clone());
        let field = match fields.iter().position(|f| *f == fname) {
            Some(f) => f,
            None => {
                fields.push(fname);
                fields.len() - 1
            }
        };
        bodies.push(Body {
            name,
            material,
            field,
            geometry,
            velocity: rb.velocity,
        });
    }
    let impact =
        crate::input::impact_spec::ImpactSpec::from_table(raw.impact.as_ref(), &bodies, &materials)
            .map_err(e)?;
    let solver = SolverConfig {
        origin: g.min,
        ncell,
        cell_size: g.cell_size,
        per_axis,
        shape,
        faces,
        end_time: t.end,
        cfl: t.cfl,
        max_steps: t.max_steps.map(|n| n as u64),
        viscosity,
        contact,
        scheme,
        pic_fraction: s.pic_fraction,
        xpic: s.xpic,
        on_material_error,
        chunk,
        fields: fields.len(),
        body_names: bodies.iter().map(|b| b.name.clone()).collect(),
        material_names: materials.iter().map(|m| m.name.clone()).collect(),
    };
    Ok(Scene {
        source: source.to_string(),
        solver,
        output_every: o.every,
        vtu: o.vtu,
        vtu_base64,
        history_every: o.history_every as u64,
        materials,
        fields,
        bodies,
        warnings,
        impact,
    })
}

fn body_geometry(rb: &RawBody, key: &dyn Fn(&str) -> String) -> Result<Geometry, String> {
    // The optional keys a shape may leave out, in the order their misuse is reported.
    let optional = [
        ("radius", rb.radius.is_some()),
        ("min", rb.min.is_some()),
        ("max", rb.max.is_some()),
        ("size", rb.size.is_some()),
        ("keep", rb.keep.is_some()),
    ];
    let only = |used: &[&str]| -> Result<(), String> {
        match optional
            .iter()
            .find(|(n, present)| *present && !used.contains(n))
        {
            Some((n, _)) => Err(format!(
                "{} is not used by shape = \"{}\"",
                key(n),
                rb.shape
            )),
            None => Ok(()),
        }
    };
    let need = |v: Option<[f64; 3]>, n: &str| -> Result<[f64; 3], String> {
        let v = v.ok_or_else(|| format!("{} is required by shape = \"{}\"", key(n), rb.shape))?;
        finite_vec(&v, &key(n))?;
        Ok(v)
    };
    type Point = [f64; 3];
    // The centre and corners of the box of `center` and `size` (every size > 0).
    let centred = || -> Result<(Point, Point, Point), String> {
        let c = need(rb.center, "center")?;
        let size = need(rb.size, "size")?;
        if !size.iter().all(|&s| s > 0.0) {
            return Err(format!(
                "{} must be > 0 on every axis, got {size:?}",
                key("size")
            ));
        }
        let min = std::array::from_fn(|d| c[d] - size[d] / 2.0);
        let max = std::array::from_fn(|d| c[d] + size[d] / 2.0);
        Ok((c, min, max))
    };
    match rb.shape.as_str() {
        "box" => {
            only(&["min", "max", "size"])?;
            let (min, max) = match (rb.min, rb.max, rb.center, rb.size) {
                (Some(_), Some(_), None, None) => (need(rb.min, "min")?, need(rb.max, "max")?),
                (None, None, Some(_), Some(_)) => {
                    let (_, min, max) = centred()?;
                    (min, max)
                }
                _ => {
                    return Err(format!(
                        "{}: a box needs either `min` and `max` or `center` and `size`",
                        key("shape")
                    ))
                }
            };
            for d in 0..3 {
                if !(max[d] > min[d]) {
                    return Err(format!(
                        "{}[{d}] = {} must be > {}[{d}] = {}",
                        key("max"),
                        max[d],
                        key("min"),
                        min[d]
                    ));
                }
            }
            Ok(Geometry::Box { min, max })
        }
        "half-box" => {
            only(&["size", "keep"])?;
            let (c, mut min, mut max) = centred()?;
            let keep = rb.keep.as_deref().ok_or_else(|| {
                format!("{} is required by shape = \"half-box\" (\"+x\", \"-x\", \"+y\", \"-y\", \"+z\" or \"-z\")", key("keep"))
            })?;
            // A sign and an axis letter: "+x" keeps the half of larger x.
            let (axis, plus) = match keep.as_bytes() {
                &[sign @ (b'+' | b'-'), axis @ b'x'..=b'z'] => {
                    ((axis - b'x') as usize, sign == b'+')
                }
                _ => {
                    return Err(format!(
                    "{} = \"{keep}\": expected \"+x\", \"-x\", \"+y\", \"-y\", \"+z\" or \"-z\"",
                    key("keep")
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
        "sphere" => {
            only(&["radius"])?;
            let c = need(rb.center, "center")?;
            let r = rb
                .radius
                .ok_or_else(|| format!("{} is required by shape = \"sphere\"", key("radius")))?;
            if !(r > 0.0 && r.is_finite()) {
                return Err(format!("{} must be > 0, got {r}", key("radius")));
            }
            Ok(Geometry::Sphere {
                center: c,
                radius: r,
            })
        }
        s => Err(format!(
            "{} = \"{s}\": expected \"box\", \"half-box\" or \"sphere\"",
            key("shape")
        )),
    }
}
