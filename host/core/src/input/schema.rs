//! The scene schema: every table and every key a scene accepts, with its type, unit, default,
//! allowed values and meaning, declared once. `brittle report scene` writes `docs/scene.md`
//! from it; the `[impact]` table's unknown-key message lists its keys from it; the tests
//! check that the parser accepts exactly these keys (`tests/scene_schema.rs`) and that each
//! stated default is the value the parser uses when the key is left out.
//!
//! Dotted paths are those of `brittle run --set`: `bodies.N.radius` is the key `radius` of
//! the `N`-th `[[bodies]]` entry (from 0), `materials.NAME.preset` the key `preset` of the
//! table `[materials.NAME]`.

/// What a key holds when a scene leaves it out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeyDefault {
    /// The key must be given.
    Required,
    /// A TOML value: leaving the key out is the same as giving it this value.
    Value(&'static str),
    /// No single value (it depends on other keys, or the key is optional); the text says
    /// what happens without it.
    Text(&'static str),
}

/// One key of a scene.
#[derive(Clone, Copy, Debug)]
pub struct SceneKey {
    /// Dotted path, e.g. `grid.cell_size`, `bodies.N.radius`, `materials.NAME.preset`.
    pub path: &'static str,
    /// TOML type: `float`, `integer`, `number` (either), `boolean`, `string` or `[float; 3]`.
    pub kind: &'static str,
    /// SI unit (`-` for a number without one, empty for a string or a boolean).
    pub unit: &'static str,
    /// Value without the key.
    pub default: KeyDefault,
    /// Admissible range or values.
    pub allowed: &'static str,
    /// One line of meaning.
    pub meaning: &'static str,
    /// An example value (TOML).
    pub example: &'static str,
}

impl SceneKey {
    /// The table part of the path (`grid`, `bodies.N`, `materials.NAME`).
    pub fn table(&self) -> &'static str {
        self.path.rsplit_once('.').map_or("", |(t, _)| t)
    }

    /// The key's own name (the last segment of its path).
    pub fn name(&self) -> &'static str {
        self.path.rsplit_once('.').map_or(self.path, |(_, k)| k)
    }
}

/// One table of a scene.
#[derive(Clone, Copy, Debug)]
pub struct SceneTable {
    /// Path prefix of its keys: `grid`, `bodies.N`, `materials.NAME`.
    pub path: &'static str,
    /// How it is written in TOML: `[grid]`, `[[bodies]]`, `[materials.NAME]`.
    pub header: &'static str,
    /// Whether a scene must have it.
    pub required: bool,
    /// What it is.
    pub meaning: &'static str,
}

/// The tables of a scene, in the order of `docs/scene.md`.
pub const SCENE_TABLES: &[SceneTable] = &[
    SceneTable {
        path: "grid",
        header: "[grid]",
        required: true,
        meaning: "The background grid: an axis-aligned box of cubic cells, and how the bodies are seeded with particles.",
    },
    SceneTable {
        path: "boundary",
        header: "[boundary]",
        required: false,
        meaning: "The six faces of the grid. A symmetric (roller) face makes a half model the mirrored full model; a fixed face holds the nodes on it (no slip).",
    },
    SceneTable {
        path: "time",
        header: "[time]",
        required: true,
        meaning: "End time and time step. dt = cfl h / max(c + |v|) over the particles, further limited by the contact springs while bodies touch.",
    },
    SceneTable {
        path: "output",
        header: "[output]",
        required: false,
        meaning: "What the run folder receives: VTU frames with a ParaView series (particles.pvd), history.csv and summary.json.",
    },
    SceneTable {
        path: "viscosity",
        header: "[viscosity]",
        required: false,
        meaning: "Artificial bulk viscosity q = rho (A1 c |D| h + A2 (D h)^2) in compression (D = tr d < 0); it supplies the shock entropy.",
    },
    SceneTable {
        path: "contact",
        header: "[contact]",
        required: false,
        meaning: "Particle-pair penalty contact between bodies in different velocity fields (host/README.md, Contact).",
    },
    SceneTable {
        path: "solver",
        header: "[solver]",
        required: false,
        meaning: "Update scheme, velocity filter, material error policy and the parallel chunk size.",
    },
    SceneTable {
        path: "loads",
        header: "[loads]",
        required: false,
        meaning: "Loads on every particle: a uniform body-force acceleration (gravity), whose work and impulse the balance books.",
    },
    SceneTable {
        path: "materials.NAME",
        header: "[materials.NAME]",
        required: true,
        meaning: "A named material (at least one): a preset or a parameter file, the model switches, and any library property by name.",
    },
    SceneTable {
        path: "bodies.N",
        header: "[[bodies]]",
        required: true,
        meaning: "A body (at least one): its shape, material, velocity field and initial velocity. Bodies in one field are bonded through the grid; bodies in different fields meet only through pair contact.",
    },
    SceneTable {
        path: "impact",
        header: "[impact]",
        required: false,
        meaning: "Impact measurements (crater, failed zone, damage fronts, wave positions): impact.csv, impact_plane.csv and the run figures. The projectile must move along one coordinate axis.",
    },
];

/// The path of the row that stands for every library property of a material table.
pub const PROPERTY_KEY: &str = "materials.NAME.PROPERTY";

/// The default text of a box corner.
const BOX_CORNER: &str =
    "none: a box gives `min` and `max` (or `center` and `size`); other shapes take neither";

/// Every key of a scene, table by table in the order of [`SCENE_TABLES`].
pub const SCENE_KEYS: &[SceneKey] = &[
    // [grid]
    SceneKey {
        path: "grid.min",
        kind: "[float; 3]",
        unit: "m",
        default: KeyDefault::Required,
        allowed: "finite, < `grid.max` on every axis",
        meaning: "Lower corner of the grid.",
        example: "[0.0, -0.02, -0.02]",
    },
    SceneKey {
        path: "grid.max",
        kind: "[float; 3]",
        unit: "m",
        default: KeyDefault::Required,
        allowed: "finite, > `grid.min` on every axis",
        meaning: "Upper corner of the grid, rounded up to whole cells.",
        example: "[0.02, 0.02, 0.03]",
    },
    SceneKey {
        path: "grid.cell_size",
        kind: "float",
        unit: "m",
        default: KeyDefault::Required,
        allowed: "> 0, at most 4e8 grid nodes",
        meaning: "Edge h of the cubic cells.",
        example: "0.002",
    },
    SceneKey {
        path: "grid.ppc",
        kind: "integer",
        unit: "-",
        default: KeyDefault::Value("8"),
        allowed: "1, 8, 27 or 64",
        meaning: "Particles per cell (n³, seeded on a regular n × n × n lattice in each cell).",
        example: "8",
    },
    SceneKey {
        path: "grid.shape",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"ugimp\""),
        allowed: "\"ugimp\", \"cpgimp\"",
        meaning: "GIMP shape function: uGIMP keeps the particle half-width h/(2n); cpGIMP stretches it with the deformation gradient.",
        example: "\"cpgimp\"",
    },
    // [boundary]
    SceneKey {
        path: "boundary.x_min",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"free\""),
        allowed: "\"free\", \"symmetric\" (or \"roller\"), \"fixed\"",
        meaning: "Face of smallest x.",
        example: "\"symmetric\"",
    },
    SceneKey {
        path: "boundary.x_max",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"free\""),
        allowed: "\"free\", \"symmetric\" (or \"roller\"), \"fixed\"",
        meaning: "Face of largest x.",
        example: "\"fixed\"",
    },
    SceneKey {
        path: "boundary.y_min",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"free\""),
        allowed: "\"free\", \"symmetric\" (or \"roller\"), \"fixed\"",
        meaning: "Face of smallest y.",
        example: "\"symmetric\"",
    },
    SceneKey {
        path: "boundary.y_max",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"free\""),
        allowed: "\"free\", \"symmetric\" (or \"roller\"), \"fixed\"",
        meaning: "Face of largest y.",
        example: "\"symmetric\"",
    },
    SceneKey {
        path: "boundary.z_min",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"free\""),
        allowed: "\"free\", \"symmetric\" (or \"roller\"), \"fixed\"",
        meaning: "Face of smallest z.",
        example: "\"fixed\"",
    },
    SceneKey {
        path: "boundary.z_max",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"free\""),
        allowed: "\"free\", \"symmetric\" (or \"roller\"), \"fixed\"",
        meaning: "Face of largest z.",
        example: "\"free\"",
    },
    // [time]
    SceneKey {
        path: "time.end",
        kind: "float",
        unit: "s",
        default: KeyDefault::Required,
        allowed: "> 0",
        meaning: "Simulated end time.",
        example: "20e-6",
    },
    SceneKey {
        path: "time.cfl",
        kind: "float",
        unit: "-",
        default: KeyDefault::Value("0.3"),
        allowed: "(0, 1]",
        meaning: "Courant number of the step dt = cfl h / max(c + |v|).",
        example: "0.3",
    },
    SceneKey {
        path: "time.max_steps",
        kind: "integer",
        unit: "-",
        default: KeyDefault::Text("no limit"),
        allowed: ">= 1",
        meaning: "Stop after this many steps even if `time.end` is not reached.",
        example: "100",
    },
    // [output]
    SceneKey {
        path: "output.every",
        kind: "float",
        unit: "s",
        default: KeyDefault::Value("0.0"),
        allowed: ">= 0",
        meaning: "Time between VTU frames; 0 writes the first and the last frame only.",
        example: "2e-6",
    },
    SceneKey {
        path: "output.vtu",
        kind: "boolean",
        unit: "",
        default: KeyDefault::Value("true"),
        allowed: "true, false",
        meaning: "Write VTU frames and particles.pvd (history.csv and summary.json are always written).",
        example: "false",
    },
    SceneKey {
        path: "output.format",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"base64\""),
        allowed: "\"base64\" (or \"binary\"), \"ascii\"",
        meaning: "Encoding of the VTU data arrays.",
        example: "\"ascii\"",
    },
    SceneKey {
        path: "output.history_every",
        kind: "integer",
        unit: "-",
        default: KeyDefault::Value("1"),
        allowed: ">= 1",
        meaning: "Steps between rows of history.csv (energies, momentum, dt).",
        example: "10",
    },
    // [viscosity]
    SceneKey {
        path: "viscosity.enabled",
        kind: "boolean",
        unit: "",
        default: KeyDefault::Value("true"),
        allowed: "true, false",
        meaning: "Whether the artificial viscosity acts (off: the `q` arrays are not allocated).",
        example: "false",
    },
    SceneKey {
        path: "viscosity.linear",
        kind: "float",
        unit: "-",
        default: KeyDefault::Value("0.2"),
        allowed: ">= 0",
        meaning: "Linear coefficient A1.",
        example: "0.2",
    },
    SceneKey {
        path: "viscosity.quadratic",
        kind: "float",
        unit: "-",
        default: KeyDefault::Value("2.0"),
        allowed: ">= 0",
        meaning: "Quadratic coefficient A2.",
        example: "2.0",
    },
    // [contact]
    SceneKey {
        path: "contact.kind",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"friction\""),
        allowed: "\"friction\", \"no-slip\"",
        meaning: "Coulomb friction with `contact.friction`, or tangential stick.",
        example: "\"no-slip\"",
    },
    SceneKey {
        path: "contact.friction",
        kind: "float",
        unit: "-",
        default: KeyDefault::Value("0.0"),
        allowed: ">= 0",
        meaning: "Coulomb coefficient mu (0: frictionless); unused with `kind = \"no-slip\"`.",
        example: "0.3",
    },
    SceneKey {
        path: "contact.penalty",
        kind: "float",
        unit: "-",
        default: KeyDefault::Value("1.0"),
        allowed: "[1e-3, 1e3]",
        meaning: "beta of the pair stiffness k = beta (r_p + r_q) M_pq (M the P-wave modulus rho0 c_L^2).",
        example: "1.0",
    },
    SceneKey {
        path: "contact.guard_depth",
        kind: "float",
        unit: "-",
        default: KeyDefault::Value("0.5"),
        allowed: "[0, 1]",
        meaning: "Overlap, as a fraction of r_p + r_q, past which an approaching pair is stopped by an inelastic impulse.",
        example: "0.5",
    },
    SceneKey {
        path: "contact.max_omega_dt",
        kind: "float",
        unit: "-",
        default: KeyDefault::Value("0.08"),
        allowed: "[1e-3, 2]",
        meaning: "Time step limit omega_max dt of the pair springs while pairs touch or are about to.",
        example: "0.08",
    },
    // [solver]
    SceneKey {
        path: "solver.scheme",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"usl\""),
        allowed: "\"usl\", \"musl\"",
        meaning: "Update-stress-last, or MUSL (the updated particle momenta re-mapped to the grid before the velocity gradient).",
        example: "\"musl\"",
    },
    SceneKey {
        path: "solver.pic_fraction",
        kind: "float",
        unit: "-",
        default: KeyDefault::Value("0.0"),
        allowed: "[0, 1]",
        meaning: "Fraction of the particle velocity taken from the grid (PIC) instead of the FLIP increment.",
        example: "0.05",
    },
    SceneKey {
        path: "solver.xpic",
        kind: "boolean",
        unit: "",
        default: KeyDefault::Value("false"),
        allowed: "true, false",
        meaning: "Use XPIC(2) for the PIC part (no effect with `pic_fraction = 0`).",
        example: "true",
    },
    SceneKey {
        path: "solver.on_material_error",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"erode\""),
        allowed: "\"erode\", \"abort\"",
        meaning: "What a material update that fails after its retries does: erode the particle, or stop the run.",
        example: "\"abort\"",
    },
    SceneKey {
        path: "solver.chunk",
        kind: "integer",
        unit: "-",
        default: KeyDefault::Text("chosen from the particle count"),
        allowed: "[16, 16777216]",
        meaning: "Particles per parallel chunk (results do not depend on the thread count, but do on the chunk).",
        example: "4096",
    },
    SceneKey {
        path: "solver.seed",
        kind: "integer",
        unit: "-",
        default: KeyDefault::Value("0"),
        allowed: ">= 0",
        meaning: "Seed of the per-particle flaw realisations of materials with flaw_sampling = 1: particle i (its index in seeding order) draws its flaw counts from the stream point_seed(seed, i) with its own volume, the same on every thread count and platform.",
        example: "7",
    },
    // [loads]
    SceneKey {
        path: "loads.gravity",
        kind: "[float; 3]",
        unit: "m/s^2",
        default: KeyDefault::Value("[0.0, 0.0, 0.0]"),
        allowed: "finite",
        meaning: "Body-force acceleration g on every particle (v* = v + (f/m + g) dt on the grid); its work and impulse are booked (energy_j.body_force_work).",
        example: "[0.0, 0.0, -9.81]",
    },
    SceneKey {
        path: "loads.gravity_ramp",
        kind: "float",
        unit: "s",
        default: KeyDefault::Value("0.0"),
        allowed: "finite, >= 0",
        meaning: "Time over which the body force rises linearly from zero to `loads.gravity` (g(t) = g min(1, t/ramp), taken at each step's midpoint; 0: all at once). A slow rise lets bodies that start unstressed settle quasi-statically instead of ringing.",
        example: "20e-6",
    },
    // [materials.NAME]
    SceneKey {
        path: "materials.NAME.preset",
        kind: "string",
        unit: "",
        default: KeyDefault::Text("none: give `preset` or `file`"),
        allowed: "\"basalt\", \"pyrex\"",
        meaning: "Base parameters (paper Table 1).",
        example: "\"pyrex\"",
    },
    SceneKey {
        path: "materials.NAME.file",
        kind: "string",
        unit: "",
        default: KeyDefault::Text("none: give `preset` or `file`"),
        allowed: "a TOML parameter file, relative to the scene's folder",
        meaning: "Parameters from a file (its keys: `preset` and property names); with `preset` too, the file's properties override the preset's.",
        example: "\"rock.toml\"",
    },
    SceneKey {
        path: "materials.NAME.damage",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"interaction\""),
        allowed: "\"interaction\", \"no-interaction\", \"off\"",
        meaning: "Damage model (property `damage_model` 2, 1, 0; give one of the two).",
        example: "\"off\"",
    },
    SceneKey {
        path: "materials.NAME.eos",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"mie-gruneisen\""),
        allowed: "\"mie-gruneisen\", \"linear\"",
        meaning: "Equation of state (property `eos_model` 1, 0; give one of the two).",
        example: "\"linear\"",
    },
    SceneKey {
        path: PROPERTY_KEY,
        kind: "number",
        unit: "see properties.md",
        default: KeyDefault::Text("the preset's (or the file's) value"),
        allowed: "each property's admissible range (properties.md)",
        meaning: "Any library property by name; every 0/1 switch (e.g. `heating`, `failure`, `granular_flow`, `flaw_sampling`) also takes true/false.",
        example: "flaw_density = 1e13",
    },
    // [[bodies]]
    SceneKey {
        path: "bodies.N.name",
        kind: "string",
        unit: "",
        default: KeyDefault::Text("\"bodyN\""),
        allowed: "any",
        meaning: "Name (in messages, `--explain`, the summary and `impact.projectile`).",
        example: "\"projectile\"",
    },
    SceneKey {
        path: "bodies.N.material",
        kind: "string",
        unit: "",
        default: KeyDefault::Required,
        allowed: "the NAME of a `[materials.NAME]` table",
        meaning: "Its material.",
        example: "\"glass\"",
    },
    SceneKey {
        path: "bodies.N.shape",
        kind: "string",
        unit: "",
        default: KeyDefault::Required,
        allowed: "\"box\", \"half-box\", \"sphere\"",
        meaning: "Geometry: a box (`min` and `max`, or `center` and `size`), the half of the box of `center` and `size` that `keep` names, or a sphere (`center`, `radius`).",
        example: "\"sphere\"",
    },
    SceneKey {
        path: "bodies.N.field",
        kind: "string",
        unit: "",
        default: KeyDefault::Text("the body's name (a field of its own)"),
        allowed: "any",
        meaning: "Velocity field: bodies that share one are bonded through the grid.",
        example: "\"target\"",
    },
    SceneKey {
        path: "bodies.N.velocity",
        kind: "[float; 3]",
        unit: "m/s",
        default: KeyDefault::Value("[0.0, 0.0, 0.0]"),
        allowed: "finite",
        meaning: "Initial velocity of every particle of the body.",
        example: "[0.0, 0.0, -2200.0]",
    },
    SceneKey {
        path: "bodies.N.min",
        kind: "[float; 3]",
        unit: "m",
        default: KeyDefault::Text(BOX_CORNER),
        allowed: "finite, < `max` on every axis",
        meaning: "Lower corner of a box.",
        example: "[0.0, -0.03, -0.03]",
    },
    SceneKey {
        path: "bodies.N.max",
        kind: "[float; 3]",
        unit: "m",
        default: KeyDefault::Text(BOX_CORNER),
        allowed: "finite, > `min` on every axis",
        meaning: "Upper corner of a box.",
        example: "[0.03, 0.0, 0.03]",
    },
    SceneKey {
        path: "bodies.N.center",
        kind: "[float; 3]",
        unit: "m",
        default: KeyDefault::Text("required by \"sphere\" and \"half-box\", and by a box given by `size`"),
        allowed: "finite",
        meaning: "Centre of a sphere, or of the (whole) box of `size`.",
        example: "[0.0, 0.0, 0.034]",
    },
    SceneKey {
        path: "bodies.N.size",
        kind: "[float; 3]",
        unit: "m",
        default: KeyDefault::Text("required by \"half-box\", and by a box given by `center`"),
        allowed: "> 0 on every axis",
        meaning: "Edge lengths of the box centred on `center` (for \"half-box\": of the whole box).",
        example: "[0.06, 0.06, 0.06]",
    },
    SceneKey {
        path: "bodies.N.radius",
        kind: "float",
        unit: "m",
        default: KeyDefault::Text("required by \"sphere\""),
        allowed: "> 0",
        meaning: "Radius of a sphere.",
        example: "0.00325",
    },
    SceneKey {
        path: "bodies.N.keep",
        kind: "string",
        unit: "",
        default: KeyDefault::Text("required by \"half-box\""),
        allowed: "\"+x\", \"-x\", \"+y\", \"-y\", \"+z\", \"-z\"",
        meaning: "Which half of the box a half-box keeps: \"+x\" the half of larger x (the cut is the plane through `center`).",
        example: "\"+x\"",
    },
    // [impact]
    SceneKey {
        path: "impact.projectile",
        kind: "string",
        unit: "",
        default: KeyDefault::Value("\"projectile\""),
        allowed: "the name of a body; the bodies in other velocity fields are the target",
        meaning: "The projectile; its velocity must be along one coordinate axis, and it must start outside the target.",
        example: "\"projectile\"",
    },
    SceneKey {
        path: "impact.support",
        kind: "string",
        unit: "",
        default: KeyDefault::Text("none"),
        allowed: "the name of a body outside the projectile's velocity field",
        meaning: "A body the target rests on (a support table): left out of the target, so no crater, failed zone or damage front is measured in it.",
        example: "\"table\"",
    },
    SceneKey {
        path: "impact.basalt",
        kind: "string",
        unit: "",
        default: KeyDefault::Text("not reported (give `basalt`, `glass` or both)"),
        allowed: "the NAME of a material of a target body",
        meaning: "The target material reported as basalt (its damage front and failed zone).",
        example: "\"rock\"",
    },
    SceneKey {
        path: "impact.glass",
        kind: "string",
        unit: "",
        default: KeyDefault::Text("not reported (give `basalt`, `glass` or both)"),
        allowed: "the NAME of a material of a target body",
        meaning: "The target material reported as glass.",
        example: "\"glass\"",
    },
    SceneKey {
        path: "impact.damage_threshold",
        kind: "float",
        unit: "-",
        default: KeyDefault::Value("0.1"),
        allowed: "> 0",
        meaning: "Damage at or above which a point is in the damage zone (0.1: D_c of Table 1).",
        example: "0.1",
    },
    SceneKey {
        path: "impact.every",
        kind: "float",
        unit: "s",
        default: KeyDefault::Value("0.5e-6"),
        allowed: "> 0",
        meaning: "Time between measurements (rows of impact.csv).",
        example: "0.25e-6",
    },
];

/// The keys of the table `table` (e.g. `impact`, `bodies.N`), in schema order.
pub fn keys_of(table: &str) -> impl Iterator<Item = &'static SceneKey> + '_ {
    SCENE_KEYS.iter().filter(move |k| k.table() == table)
}

/// The names of the keys of `table`, comma-separated with a final "or" (for messages).
pub fn key_list(table: &str) -> String {
    let names: Vec<&str> = keys_of(table).map(SceneKey::name).collect();
    match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        Some((last, _)) => last.to_string(),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_belongs_to_a_table_and_appears_once() {
        for (i, k) in SCENE_KEYS.iter().enumerate() {
            assert!(
                SCENE_TABLES.iter().any(|t| t.path == k.table()),
                "{} is in no table",
                k.path
            );
            assert!(
                SCENE_KEYS[..i].iter().all(|o| o.path != k.path),
                "{} twice",
                k.path
            );
        }
        assert_eq!(
            key_list("impact"),
            "projectile, support, basalt, glass, damage_threshold or every"
        );
    }
}
