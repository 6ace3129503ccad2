//! The `[impact]` table of a scene: which body is the projectile, which materials are
//! reported, the threshold and the interval of the measurements, and the impact geometry
//! (axis, impact point, top face). The measurements themselves are in the impact layer above.

use crate::input::scene::{Body, SceneMaterial};

use tonge_ramesh::numfmt::{plain, plain_sig};

/// Default damage threshold of the damage front: D_c = 0.1 of the paper's Table 1 (both
/// materials), the damage at which crack growth turns unstable.
pub const DEFAULT_DAMAGE_THRESHOLD: f64 = 0.1;

/// Default time between measurements \[s\]: about 150 points over the paper's 77 µs.
pub const DEFAULT_EVERY: f64 = 0.5e-6;

/// Impact axis, impact point and top face (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct ImpactGeometry {
    /// Coordinate axis of the impact velocity (0, 1, 2).
    pub axis: usize,
    /// Direction of travel along `axis`: +1 or −1.
    pub sign: f64,
    /// Impact point P on the top face \[m\].
    pub point: [f64; 3],
    /// Coordinate of the top face along `axis` \[m\].
    pub top: f64,
    /// Time of first contact of the undiscretised projectile \[s\].
    pub t_impact: f64,
    /// Impact speed \[m/s\].
    pub speed: f64,
    /// Half-extent of the projectile along the axis (its radius for a sphere) \[m\].
    pub projectile_radius: f64,
}

impl ImpactGeometry {
    /// Depth d(X) = (X − P)·u below the top face \[m\] (negative above it).
    pub fn depth(&self, x: &[f64; 3]) -> f64 {
        self.sign * (x[self.axis] - self.point[self.axis])
    }

    /// Distance r(X) from the impact axis \[m\].
    pub fn radius(&self, x: &[f64; 3]) -> f64 {
        let mut r2 = 0.0;
        for d in 0..3 {
            if d != self.axis {
                r2 += (x[d] - self.point[d]).powi(2);
            }
        }
        r2.sqrt()
    }

    /// Distance |X − P| from the impact point \[m\].
    pub fn distance(&self, x: &[f64; 3]) -> f64 {
        (0..3)
            .map(|d| (x[d] - self.point[d]).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// Name of the direction of travel, e.g. "-z".
    pub fn direction(&self) -> String {
        format!(
            "{}{}",
            if self.sign < 0.0 { "-" } else { "+" },
            ["x", "y", "z"][self.axis]
        )
    }
}

/// The `[impact]` table of a scene, validated against its bodies and materials.
#[derive(Clone, Debug, PartialEq)]
pub struct ImpactSpec {
    /// Projectile body index.
    pub projectile: usize,
    /// Support body index (`support`): a body the target rests on, outside the target.
    pub support: Option<usize>,
    /// Material reported as basalt (index into the scene's materials).
    pub basalt: Option<usize>,
    /// Material reported as glass.
    pub glass: Option<usize>,
    /// Damage at or above which a point is in the damage zone [-].
    pub damage_threshold: f64,
    /// Time between measurements \[s\].
    pub every: f64,
    /// Axis, impact point, top face, impact time.
    pub geometry: ImpactGeometry,
}

fn number(v: &toml::Value, key: &str) -> Result<f64, String> {
    match v {
        toml::Value::Float(x) => Ok(*x),
        toml::Value::Integer(i) => Ok(*i as f64),
        _ => Err(format!("impact.{key} must be a number, got {v}")),
    }
}

fn string(v: &toml::Value, key: &str) -> Result<String, String> {
    v.as_str()
        .map(str::to_string)
        .ok_or_else(|| format!("impact.{key} must be a string, got {v}"))
}

impl ImpactSpec {
    /// Reads the `[impact]` table (None when the scene has none). Errors name the key and
    /// the value.
    pub fn from_table(
        table: Option<&toml::Table>,
        bodies: &[Body],
        materials: &[SceneMaterial],
    ) -> Result<Option<ImpactSpec>, String> {
        let Some(t) = table else { return Ok(None) };
        let keys = ImpactKeys::read(t)?;
        keys.check_numbers()?;
        let projectile = &keys.projectile;
        let pi = projectile_index(projectile, bodies)?;
        let support = support_index(&keys.support, pi, bodies)?;
        let targets = target_bodies(projectile, bodies, pi, support)?;
        let geometry = impact_geometry(projectile, &bodies[pi], &targets)?;
        let basalt = target_material("basalt", &keys.basalt, materials, &targets)?;
        let glass = target_material("glass", &keys.glass, materials, &targets)?;
        if basalt.is_none() && glass.is_none() {
            return Err(
                "impact: name the target materials with basalt = \"...\" and/or glass = \"...\""
                    .into(),
            );
        }
        Ok(Some(ImpactSpec {
            projectile: pi,
            support,
            basalt,
            glass,
            damage_threshold: keys.threshold,
            every: keys.every,
            geometry,
        }))
    }
}

/// The keys of the `[impact]` table, defaults filled in, not yet checked against the scene.
struct ImpactKeys {
    projectile: String,
    support: Option<String>,
    basalt: Option<String>,
    glass: Option<String>,
    threshold: f64,
    every: f64,
}

impl ImpactKeys {
    /// Reads the keys of `t`, rejecting unknown ones and values of the wrong type.
    fn read(t: &toml::Table) -> Result<ImpactKeys, String> {
        let mut keys = ImpactKeys {
            projectile: "projectile".to_string(),
            support: None,
            basalt: None,
            glass: None,
            threshold: DEFAULT_DAMAGE_THRESHOLD,
            every: DEFAULT_EVERY,
        };
        for (k, v) in t {
            match k.as_str() {
                "projectile" => keys.projectile = string(v, k)?,
                "support" => keys.support = Some(string(v, k)?),
                "basalt" => keys.basalt = Some(string(v, k)?),
                "glass" => keys.glass = Some(string(v, k)?),
                "damage_threshold" => keys.threshold = number(v, k)?,
                "every" => keys.every = number(v, k)?,
                _ => {
                    return Err(format!(
                        "impact.{k}: unknown key; expected {}",
                        crate::input::schema::key_list("impact")
                    ))
                }
            }
        }
        Ok(keys)
    }

    /// Checks that the damage threshold and the interval are finite and > 0.
    fn check_numbers(&self) -> Result<(), String> {
        let threshold = self.threshold;
        if !(threshold > 0.0 && threshold.is_finite()) {
            return Err(format!(
                "impact.damage_threshold must be > 0, got {}",
                plain(threshold)
            ));
        }
        let every = self.every;
        if !(every > 0.0 && every.is_finite()) {
            return Err(format!("impact.every must be > 0, got {}", plain(every)));
        }
        Ok(())
    }
}

/// The index of the body named `projectile`.
fn projectile_index(projectile: &str, bodies: &[Body]) -> Result<usize, String> {
    let names = || {
        bodies
            .iter()
            .map(|b| b.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    bodies
        .iter()
        .position(|b| b.name == projectile)
        .ok_or_else(|| {
            format!(
                "impact.projectile = \"{projectile}\": no body of that name (have: {})",
                names()
            )
        })
}

/// The index of the support body named `support` (None when not given): not the
/// projectile, nor in its velocity field.
fn support_index(
    support: &Option<String>,
    projectile: usize,
    bodies: &[Body],
) -> Result<Option<usize>, String> {
    let Some(name) = support else { return Ok(None) };
    let si = bodies.iter().position(|b| &b.name == name).ok_or_else(|| {
        format!(
            "impact.support = \"{name}\": no body of that name (have: {})",
            bodies
                .iter()
                .map(|b| b.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
    })?;
    if bodies[si].field == bodies[projectile].field {
        return Err(format!(
            "impact.support = \"{name}\": it is the projectile or shares its velocity field \"{}\"",
            bodies[projectile].field
        ));
    }
    Ok(Some(si))
}

/// Whether body `b` is part of the target: outside the projectile's velocity field and not
/// the support body.
pub fn is_target(bodies: &[Body], projectile: usize, support: Option<usize>, b: usize) -> bool {
    bodies[b].field != bodies[projectile].field && support != Some(b)
}

/// The target bodies: those not on the projectile's velocity field, the support body
/// excepted (at least one).
fn target_bodies<'a>(
    projectile: &str,
    bodies: &'a [Body],
    pi: usize,
    support: Option<usize>,
) -> Result<Vec<&'a Body>, String> {
    let targets: Vec<&Body> = (0..bodies.len())
        .filter(|&b| is_target(bodies, pi, support, b))
        .map(|b| &bodies[b])
        .collect();
    if targets.is_empty() {
        return Err(format!(
            "impact.projectile = \"{projectile}\": every body shares its velocity field or is the support, so there is no target"
        ));
    }
    Ok(targets)
}

/// The axis, direction and speed of the projectile's velocity `v` (along one axis only).
fn impact_axis(projectile: &str, v: [f64; 3]) -> Result<(usize, f64, f64), String> {
    let moving: Vec<usize> = (0..3).filter(|&d| v[d] != 0.0).collect();
    if moving.len() != 1 {
        return Err(format!(
            "impact.projectile = \"{projectile}\": its velocity {v:?} m/s must be non-zero along exactly one coordinate axis"
        ));
    }
    let axis = moving[0];
    Ok((axis, v[axis].signum(), v[axis].abs()))
}

/// The bounding box (lower, upper corner) of the target bodies.
fn target_extent(targets: &[&Body]) -> ([f64; 3], [f64; 3]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for b in targets {
        let (a, c) = b.geometry.bounds();
        for d in 0..3 {
            lo[d] = lo[d].min(a[d]);
            hi[d] = hi[d].max(c[d]);
        }
    }
    (lo, hi)
}

/// The impact geometry of projectile `pb` on `targets`: its axis must hit the targets'
/// top face, and it must start outside it.
fn impact_geometry(
    projectile: &str,
    pb: &Body,
    targets: &[&Body],
) -> Result<ImpactGeometry, String> {
    let (axis, sign, speed) = impact_axis(projectile, pb.velocity)?;
    let (plo, phi) = pb.geometry.bounds();
    let centre = [0, 1, 2].map(|d| 0.5 * (plo[d] + phi[d]));
    let half = 0.5 * (phi[axis] - plo[axis]);
    let (lo, hi) = target_extent(targets);
    let top = if sign < 0.0 { hi[axis] } else { lo[axis] };
    let mut point = centre;
    point[axis] = top;
    for d in (0..3).filter(|&d| d != axis) {
        if point[d] < lo[d] || point[d] > hi[d] {
            return Err(format!(
                "impact.projectile = \"{projectile}\": the impact axis through {centre:?} m misses the target (extent {:?} .. {:?} m)",
                lo, hi
            ));
        }
    }
    let gap = sign * (top - centre[axis]) - half;
    if gap < 0.0 {
        return Err(format!(
            "impact.projectile = \"{projectile}\": it starts {} m inside the target's top face ({} = {} m)",
            plain_sig(-gap, 4),
            ["x", "y", "z"][axis],
            plain(top)
        ));
    }
    Ok(ImpactGeometry {
        axis,
        sign,
        point,
        top,
        t_impact: gap / speed,
        speed,
        projectile_radius: half,
    })
}

/// The index of the material `name` given for `key` (None when not given); a target body
/// must be made of it.
fn target_material(
    key: &str,
    name: &Option<String>,
    materials: &[SceneMaterial],
    targets: &[&Body],
) -> Result<Option<usize>, String> {
    let Some(n) = name else { return Ok(None) };
    let mi = materials.iter().position(|m| &m.name == n).ok_or_else(|| {
        format!(
            "impact.{key} = \"{n}\": no [materials.{n}] table (have: {})",
            crate::input::scene::material_names(materials)
        )
    })?;
    if !targets.iter().any(|b| b.material == mi) {
        return Err(format!(
            "impact.{key} = \"{n}\": no target body is made of it"
        ));
    }
    Ok(Some(mi))
}
