//! Unit tests of the impact measurements.

use super::*;
use serde_json::json;

/// Impact along −z onto the top face z = 0 at the origin.
fn geom() -> ImpactGeometry {
    ImpactGeometry {
        axis: 2,
        sign: -1.0,
        point: [0.0, 0.0, 0.0],
        top: 0.0,
        t_impact: 0.0,
        speed: 1000.0,
        projectile_radius: 0.003,
    }
}

/// A half-space block x >= 0, |y| <= 20 mm, -20 mm <= z <= 0 on a lattice of spacing hp.
fn block(lat: &Lattice) -> Vec<[f64; 3]> {
    let hp = lat.spacing;
    let n = (0.020 / hp).round() as i64;
    let mut x = Vec::new();
    for k in 0..n {
        for j in -n..n {
            for i in 0..n {
                x.push([
                    lat.origin[0] + hp * (i as f64 + 0.5),
                    lat.origin[1] + hp * ((j + n) as f64 + 0.5),
                    lat.origin[2] + hp * (k as f64 + 0.5),
                ]);
            }
        }
    }
    x
}

fn lattice() -> Lattice {
    Lattice {
        origin: [0.0, -0.020, -0.020],
        cell: 0.002,
        spacing: 0.001,
    }
}

#[test]
fn depth_radius_distance() {
    let g = geom();
    let x = [0.003, 0.004, -0.012];
    assert!((g.depth(&x) - 0.012).abs() < 1e-15);
    assert!((g.radius(&x) - 0.005).abs() < 1e-15);
    assert!((g.distance(&x) - 0.013).abs() < 1e-15);
    assert_eq!(g.direction(), "-z");
    let up = ImpactGeometry {
        axis: 0,
        sign: 1.0,
        point: [0.01, 0.0, 0.0],
        ..geom()
    };
    assert!((up.depth(&[0.013, 0.0, 0.0]) - 0.003).abs() < 1e-15);
    assert!((up.radius(&[0.013, 0.004, 0.0]) - 0.004).abs() < 1e-15);
}

#[test]
fn lattice_index_round_trips_the_seeding_positions() {
    let lat = lattice();
    for (i, j, k) in [(0i64, 0i64, 0i64), (3, 17, 39), (12, 2, 7)] {
        let x = [
            lat.origin[0] + lat.spacing * (i as f64 + 0.5),
            lat.origin[1] + lat.spacing * (j as f64 + 0.5),
            lat.origin[2] + lat.spacing * (k as f64 + 0.5),
        ];
        assert_eq!(lat.index(&x), [i, j, k]);
    }
}

/// The seeding lattice's sites whose centre lies inside the box lo < X < hi.
fn sites(lat: &Lattice, lo: [f64; 3], hi: [f64; 3]) -> Vec<[f64; 3]> {
    let hp = lat.spacing;
    let range = |d: usize| {
        let a = ((lo[d] - lat.origin[d]) / hp).floor() as i64 - 1;
        let b = ((hi[d] - lat.origin[d]) / hp).ceil() as i64 + 1;
        a..b
    };
    let at = |d: usize, i: i64| lat.origin[d] + hp * (i as f64 + 0.5);
    let mut x = Vec::new();
    for k in range(2) {
        for j in range(1) {
            for i in range(0) {
                let p = [at(0, i), at(1, j), at(2, k)];
                if (0..3).all(|d| p[d] > lo[d] && p[d] < hi[d]) {
                    x.push(p);
                }
            }
        }
    }
    x
}

/// Glass for y < 0, basalt for y > 0 (the paper scenes' interface y = 0).
fn halves(x: &[[f64; 3]]) -> impl Fn(usize) -> Part + '_ {
    |i| {
        if x[i][1] < 0.0 {
            Part::Glass
        } else {
            Part::Basalt
        }
    }
}

#[test]
fn interface_plane_between_the_materials() {
    let lat = lattice();
    let x0 = block(&lat);
    // glass y <= -0.5 mm, basalt y >= 0.5 mm: the plane y = 0
    let f = find_interface(&x0, halves(&x0)).expect("an interface");
    assert_eq!(f.axis, 1);
    assert!(f.at.abs() < 1e-12, "at {}", f.at);
    // one material only: none
    assert_eq!(find_interface(&x0, |_| Part::Glass), None);
    assert_eq!(find_interface(&x0, |_| Part::Basalt), None);
    // glass on both sides of the basalt along y and interleaved along x and z: none
    let mixed = |i: usize| {
        if x0[i][1].abs() < 0.005 {
            Part::Basalt
        } else {
            Part::Glass
        }
    };
    assert_eq!(find_interface(&x0, mixed), None);
    // basalt below the glass along z (depth > 10 mm): the plane z = -10 mm
    let stacked = |i: usize| {
        if x0[i][2] < -0.010 {
            Part::Basalt
        } else {
            Part::Glass
        }
    };
    let f = find_interface(&x0, stacked).expect("an interface");
    assert_eq!(f.axis, 2);
    assert!((f.at + 0.010).abs() < 1e-12, "at {}", f.at);
    // the projectile and other materials do not count
    let with_projectile = |i: usize| match i % 7 {
        0 => Part::Projectile,
        1 => Part::Other,
        _ => halves(&x0)(i),
    };
    assert_eq!(
        find_interface(&x0, with_projectile).map(|f| f.axis),
        Some(1)
    );
}

/// A failed hemisphere of radius R = 12 mm around the impact point on the interface y = 0,
/// plus a failed sheet one particle thick (the glass layer y = -h_p/2) over the whole
/// interface: the sheet lies in the band |y| <= 2h and gives the interface length only;
/// the depth and radius of each material are the hemisphere's.
#[test]
fn failed_zone_of_a_hemisphere_and_an_interface_sheet() {
    let lat = Lattice {
        origin: [0.0, -0.020, -0.020],
        cell: 0.001,
        spacing: 0.0005,
    };
    let hp = lat.spacing;
    let g = geom();
    let x0 = block(&lat);
    let r_big = 0.012;
    let sheet = |x: &[f64; 3]| (x[1] + 0.5 * hp).abs() < 1e-9;
    // failed basalt 14..18 mm off in x, y and depth: not connected to the impact site
    let patch = |x: &[f64; 3]| {
        let d = g.depth(x);
        (0.014..0.018).contains(&x[0])
            && (0.014..0.018).contains(&x[1])
            && (0.014..0.018).contains(&d)
    };
    // projectile particles (failed) from 11 to 19 mm deep at y = 5.25 mm, touching the
    // hemisphere: not target, so neither counted nor a path for the fill
    let projectile = |x: &[f64; 3]| {
        (x[0] - 0.25 * 1e-3).abs() < 1e-9
            && (x[1] - 5.25e-3).abs() < 1e-9
            && (0.011..0.019).contains(&g.depth(x))
    };
    let failed: Vec<bool> = x0
        .iter()
        .map(|x| g.distance(x) < r_big || sheet(x) || patch(x) || projectile(x))
        .collect();
    let glass_or_basalt = halves(&x0);
    let part = |i: usize| {
        if projectile(&x0[i]) {
            Part::Projectile
        } else {
            glass_or_basalt(i)
        }
    };
    let f = find_interface(&x0, part).expect("an interface");
    let z = failed_zone(&g, &lat, &x0, part, &failed, Some(&f));
    // The deepest sites outside the band |y| <= 2h = 2 mm lie at |y| = 2.25 mm, x = 0.25 mm:
    // inside R when d^2 < 144 - 2.25^2 - 0.25^2 = 138.875 mm^2, so d = 11.75 mm (the sites
    // lie at odd multiples of h_p/2 = 0.25 mm) and the depth is 11.75 + 0.25 = 12 mm = R.
    for (depth, m) in [(z.depth_basalt, "basalt"), (z.depth_glass, "glass")] {
        assert!((depth - r_big).abs() < 1e-12, "{m} depth {depth}");
    }
    // the farthest site inside R lies within h_p sqrt(3)/2 of the sphere (every cube of
    // side h_p holds a site), so with + h_p/2 the radius is R to within h_p/2
    for (radius, m) in [(z.radius_basalt, "basalt"), (z.radius_glass, "glass")] {
        assert!((radius - r_big).abs() <= 0.5 * hp, "{m} radius {radius}");
    }
    // the sheet's far corner: x = 19.75 mm, y = -0.25 mm, depth 19.75 mm
    let corner = (2.0 * 0.01975f64.powi(2) + 0.00025f64.powi(2)).sqrt() + 0.5 * hp;
    assert!(
        (z.interface_length - corner).abs() < 1e-12,
        "interface length {} against {corner}",
        z.interface_length
    );
    let connected = x0
        .iter()
        .filter(|x| (g.distance(x) < r_big || sheet(x)) && !projectile(x))
        .count();
    assert_eq!(z.particles, connected);
    // without an interface there is no band: the sheet is glass like the rest, and the
    // glass zone reaches the far corner of the block at depth 19.75 + 0.25 mm
    let z = failed_zone(&g, &lat, &x0, part, &failed, None);
    assert_eq!(z.interface_length, 0.0);
    assert!((z.depth_glass - 0.020).abs() < 1e-12, "{}", z.depth_glass);
    assert!((z.radius_glass - corner).abs() < 1e-12);
    assert!((z.depth_basalt - r_big).abs() <= hp, "{}", z.depth_basalt);
    // nothing failed within h of the impact point: no failed zone
    let far: Vec<bool> = x0.iter().map(patch).collect();
    assert_eq!(
        failed_zone(&g, &lat, &x0, part, &far, Some(&f)),
        FailedZone::default()
    );
}

/// The target's top layer sites with radius in (lo, hi], copied one and two layers of h_p
/// higher: a ring of full density two particles thick on the face.
fn ring(g: &ImpactGeometry, lat: &Lattice, x0: &[[f64; 3]], lo: f64, hi: f64) -> Vec<[f64; 3]> {
    let hp = lat.spacing;
    let mut out = Vec::new();
    for x in x0 {
        let r = g.radius(x);
        if g.depth(x) < hp && r > lo && r <= hi {
            for layer in [1.0, 2.0] {
                let mut y = *x;
                y[2] += layer * hp;
                out.push(y);
            }
        }
    }
    out
}

/// A sparse cloud above the face: one site in 27 of a lattice of spacing 3 h_p (density 1/27
/// in every third layer), `n` particles from 5 mm above the face up.
fn cloud(lat: &Lattice, n: usize) -> Vec<[f64; 3]> {
    let s = 3.0 * lat.spacing;
    (0..n)
        .map(|m| {
            [
                0.0005 + s * (m % 6) as f64,
                -0.0095 + s * ((m / 6) % 7) as f64,
                0.0055 + s * (m / 42) as f64,
            ]
        })
        .collect()
}

/// A bowl removed from the top face: the spherical cap of opening radius a = 10 mm and depth
/// b = 4 mm (sphere radius R_s = (a^2 + b^2)/(2b) = 14.5 mm, centre 10.5 mm above the face),
/// the removed particles thrown above the face as a sparse cloud; on the half model
/// (symmetric plane x = 0) and on the full target (full annuli).
#[test]
fn crater_of_a_displaced_bowl_with_a_rim() {
    let lat = lattice();
    let hp = lat.spacing;
    let g = geom();
    let (a, b) = (0.010, 0.004);
    let rs = (a * a + b * b) / (2.0 * b);
    let centre = [0.0, 0.0, rs - b];
    let in_cap = |x: &[f64; 3]| {
        let d2: f64 = (0..3).map(|k| (x[k] - centre[k]).powi(2)).sum();
        d2 < rs * rs && g.depth(x) >= 0.0
    };
    for x_lo in [0.0, -0.020] {
        let x0 = sites(&lat, [x_lo, -0.020, -0.020], [0.020, 0.020, 0.0]);
        let hole = HoleReference::new(&g, &lat, &x0, |_| true);
        let mut x: Vec<[f64; 3]> = x0.iter().copied().filter(|p| !in_cap(p)).collect();
        let removed = x0.len() - x.len();
        assert!(removed > 100, "{removed} removed");
        x.extend(cloud(&lat, removed));
        let c = hole.measure(&g, &x, |_| true);
        // Axis column (r <= max(h, 2 h_p) = 2 mm): the layer at d = 3.5 mm is in the cap out
        // to r^2 < 14.5^2 - 14^2 (3.77 mm), the layer at 4.5 mm is below the sphere's
        // bottom: the surface is 4.5 - 0.5 = 4 mm = b.
        assert!(
            (c.depth - b).abs() < 1e-12,
            "x >= {x_lo}: depth {}",
            c.depth
        );
        // The top layer (d = h_p/2) is cut out to r^2 < 14.5^2 - 11^2 (9.45 mm), the layer
        // below (d = 1.5 mm) out to r^2 < 14.5^2 - 12^2 (8.14 mm): the columns out to the
        // 9 mm edge are below the face, the annulus (9, 10] mm is partly cut at the face
        // (and back at it when at least half its top layer is left), the next one is intact.
        // The opening radius is the 9 or the 10 mm edge: the diameter is 2a to within 2 h_p,
        // the general tolerance (the radius is an annulus edge, h_p apart, and the surface
        // counts as back at the face within h_p/2 of it, slightly inside a).
        assert!(
            [0.018, 0.020]
                .iter()
                .any(|d| (c.diameter - d).abs() < 1e-12),
            "x >= {x_lo}: diameter {}",
            c.diameter
        );
        assert!((c.diameter - 2.0 * a).abs() <= 2.0 * hp + 1e-12);
        // no raised rim: rim to rim is the opening
        assert_eq!(c.rim_diameter, c.diameter);
        // a ring two particles high above the face over 13 < r <= 14 mm (the annulus
        // (13, 14] mm of the columns, mid radius 13.5 mm)
        x.extend(ring(&g, &lat, &x0, 0.013, 0.014));
        let c = hole.measure(&g, &x, |_| true);
        assert!((c.depth - b).abs() < 1e-12);
        assert!((c.diameter - 2.0 * a).abs() <= 2.0 * hp + 1e-12);
        assert!(
            (c.rim_diameter - 2.0 * 0.0135).abs() <= hp,
            "x >= {x_lo}: rim {}",
            c.rim_diameter
        );
        // the ring's surface: 2 h_p above the face
        let s = hole.surface(&g, &x, |_| true);
        let k = hole.column(0.0135);
        assert!((s[k].unwrap() + 2.0 * hp).abs() < 1e-12, "{:?}", s[k]);
    }
}

#[test]
fn undisturbed_block_has_no_crater_even_under_ejecta() {
    let lat = lattice();
    let hp = lat.spacing;
    let g = geom();
    let x0 = block(&lat);
    let hole = HoleReference::new(&g, &lat, &x0, |_| true);
    assert_eq!(hole.inner, 0.002);
    assert_eq!((hole.column(0.002), hole.column(0.0021)), (0, 1));
    assert_eq!(hole.column(0.003), 1);
    // the top layer of the half block within r <= 2 mm: (x, y) = (0.5, +-0.5), (0.5, +-1.5),
    // (1.5, +-0.5) mm
    assert_eq!(hole.reference[0], 6);
    assert_eq!(hole.measure(&g, &x0, |_| true), Crater::default());
    for z in hole.surface(&g, &x0, |_| true) {
        assert_eq!(z, Some(0.0));
    }
    // a sparse ejecta cloud and a lone fragment one layer thick (a full disc r < 6 mm at
    // 5.5 mm above the face) are not the surface
    let mut x = x0.clone();
    x.extend(cloud(&lat, 500));
    x.extend(
        x0.iter()
            .filter(|p| g.depth(p) < hp && g.radius(p) < 0.006)
            .map(|p| [p[0], p[1], p[2] + 0.006]),
    );
    assert_eq!(hole.measure(&g, &x, |_| true), Crater::default());
    // the same fragment two layers thick is material on the face: a mound, no hole
    x.extend(
        x0.iter()
            .filter(|p| g.depth(p) < hp && g.radius(p) < 0.006)
            .map(|p| [p[0], p[1], p[2] + 0.005]),
    );
    let s = hole.surface(&g, &x, |_| true);
    assert!((s[0].unwrap() + 0.006).abs() < 1e-12, "{:?}", s[0]);
    assert_eq!(hole.measure(&g, &x, |_| true).diameter, 0.0);
    // all material pushed below the face by 3 h_p within r <= 5 mm (columns 0..3): a hole
    // 3 mm deep and 2 x 5 mm wide
    let x: Vec<[f64; 3]> = x0
        .iter()
        .map(|p| {
            if g.radius(p) <= 0.005 {
                [p[0], p[1], p[2] - 3.0 * hp]
            } else {
                *p
            }
        })
        .collect();
    let c = hole.measure(&g, &x, |_| true);
    assert!((c.depth - 0.003).abs() < 1e-12, "depth {}", c.depth);
    assert!(
        (c.diameter - 0.010).abs() < 1e-12,
        "diameter {}",
        c.diameter
    );
    // nothing left: the hole goes through the 20 mm target
    let c = hole.measure(&g, &x0, |_| false);
    assert!((c.depth - 0.020).abs() < 1e-12, "depth {}", c.depth);
    // an empty reference (no target): nothing to measure
    let empty = HoleReference::new(&g, &lat, &[], |_| true);
    assert_eq!(empty.measure(&g, &x0, |_| true), Crater::default());
}

/// An impact site offset from the origin (the experiment's scenes: 5 mm along +y, still on the
/// half model's symmetry plane x = 0): a flat-bottomed hole of radius 3 mm and depth 3 mm
/// around the offset axis is measured around that axis, not around the origin.
#[test]
fn crater_is_measured_around_an_offset_axis() {
    let lat = lattice();
    let at = |y: f64| ImpactGeometry {
        point: [0.0, y, 0.0],
        ..geom()
    };
    let g = at(0.005);
    let x0 = sites(&lat, [0.0, -0.020, -0.020], [0.020, 0.020, 0.0]);
    // the sites (half-integer mm) within r <= 3 mm of the axis and above d = 3 mm removed
    // (no site lies at r = 3 mm exactly: a^2 + b^2 = 9 has no half-integer solution)
    let x: Vec<[f64; 3]> = x0
        .iter()
        .copied()
        .filter(|p| !(g.radius(p) <= 0.003 && g.depth(p) < 0.003))
        .collect();
    let hole = HoleReference::new(&g, &lat, &x0, |_| true);
    let c = hole.measure(&g, &x, |_| true);
    // axis column r <= 2 mm: first layer left at d = 3.5 mm, surface 3.5 - 0.5 = 3 mm
    assert!((c.depth - 0.003).abs() < 1e-12, "depth {}", c.depth);
    // annulus (2, 3] mm cut to 3 mm, (3, 4] mm intact: the opening is the 3 mm edge
    assert!(
        (c.diameter - 0.006).abs() < 1e-12,
        "diameter {}",
        c.diameter
    );
    // measured around the origin instead, the axis column (r <= 2 mm about y = 0, all of
    // it more than 3 mm from the offset axis) is intact: no hole
    let g0 = at(0.0);
    let hole0 = HoleReference::new(&g0, &lat, &x0, |_| true);
    assert_eq!(hole0.measure(&g0, &x, |_| true), Crater::default());
}

#[test]
fn damage_front_is_the_farthest_damaged_initial_position() {
    let g = geom();
    let x0 = vec![
        [0.0, 0.0, -0.001],
        [0.0, 0.006, -0.008],
        [0.02, 0.0, -0.02],
        [0.0, 0.03, 0.0],
    ];
    let d = vec![0.5, 0.1, 0.05, 0.2];
    let (f, n) = damage_front(&g, &x0, &d, |i| i != 3, 0.1);
    assert!((f - 0.010).abs() < 1e-15, "front {f}");
    assert_eq!(n, 2);
    assert_eq!(damage_front(&g, &x0, &d, |_| true, 0.6), (0.0, 0));
}

#[test]
fn wave_positions() {
    assert_eq!(wave_position(5000.0, 1e-6, 2e-6), 0.0);
    assert!((wave_position(5000.0, 3e-6, 1e-6) - 0.010).abs() < 1e-15);
    let m = tonge_ramesh::Material::new(tonge_ramesh::Params::preset("pyrex").unwrap()).unwrap();
    let (cp, cs) = wave_speeds(&m);
    // Table 1: rho0 = 2230 kg/m^3, C0 = 4564 m/s, G = 27 GPa; K0 = rho0 C0^2
    let k0 = 2230.0 * 4564.0f64.powi(2);
    assert!((cp - ((k0 + 4.0 / 3.0 * 27e9) / 2230.0).sqrt()).abs() < 1e-6 * cp);
    assert!((cs - (27e9 / 2230.0f64).sqrt()).abs() < 1e-6 * cs);
}

/// Scene pieces shared with the host's integration tests.
#[path = "../../../tests/common/scene_text.rs"]
mod scene_text;

/// A 2 km/s glass ball (radius 3 mm, 1 mm above the target) on the split glass/basalt target
/// of side 10 mm: bodies "g", "b" and "ball".
fn scene_toml() -> String {
    format!(
        "{grid}[boundary]\nx_min = \"symmetric\"\n{time}{glass}{rock}{bodies}",
        grid = scene_text::grid([0.0, -0.01, -0.01], [0.01, 0.01, 0.02], 0.002),
        time = scene_text::end_time(1e-6),
        glass = scene_text::preset("glass", "pyrex"),
        rock = scene_text::preset("rock", "basalt"),
        bodies =
            scene_text::split_target_and_projectile(["g", "b", "ball"], 0.01, 0.014, 0.003, 2000.0),
    )
}

fn load(extra: &str, sets: &[&str]) -> Result<Scene, String> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    crate::input::scene::load(&(scene_toml() + extra), "test", Path::new("."), &sets)
}

#[test]
fn spec_from_scene() {
    let s = load(
        "[impact]\nprojectile = \"ball\"\nbasalt = \"rock\"\nglass = \"glass\"\n",
        &[],
    )
    .unwrap();
    let spec = s.impact.expect("impact table");
    let g = &spec.geometry;
    assert_eq!((g.axis, g.sign), (2, -1.0));
    assert_eq!(g.point, [0.0, 0.0, 0.01]);
    // gap 14 - 3 - 10 = 1 mm at 2 km/s
    assert!((g.t_impact - 0.5e-6).abs() < 1e-15);
    assert_eq!((spec.basalt, spec.glass), (Some(1), Some(0)));
    assert_eq!(spec.damage_threshold, DEFAULT_DAMAGE_THRESHOLD);
    assert!(load("", &[]).unwrap().impact.is_none());
}

/// The impact point follows the projectile's centre (an offset impact site), and a support
/// body is left out of the target: the top face and the target materials are the others'.
#[test]
fn offset_impact_point_and_support_body_from_the_scene() {
    let base = "[impact]\nprojectile = \"ball\"\nglass = \"glass\"\n";
    let s = load(base, &["bodies.2.center=[0.0,0.004,0.014]"]).unwrap();
    let spec = s.impact.unwrap();
    assert_eq!(spec.geometry.point, [0.0, 0.004, 0.01]);
    assert_eq!(spec.support, None);
    // body "b" (the basalt half, y > 0) as the support: the target is the glass half alone
    let s = load(base, &["impact.support=\"b\""]).unwrap();
    let spec = s.impact.unwrap();
    assert_eq!(spec.support, Some(1));
    assert!(!is_target(&s.bodies, spec.projectile, spec.support, 1));
    assert!(is_target(&s.bodies, spec.projectile, spec.support, 0));
    assert!(!is_target(&s.bodies, spec.projectile, spec.support, 2));
    let e = load(base, &["impact.support=\"b\"", "impact.basalt=\"rock\""]).unwrap_err();
    assert!(
        e.contains("impact.basalt = \"rock\": no target body is made of it"),
        "{e}"
    );
    let e = load(base, &["impact.support=\"nope\""]).unwrap_err();
    assert!(
        e.contains("impact.support = \"nope\": no body of that name (have: g, b, ball)"),
        "{e}"
    );
    let e = load(base, &["impact.support=\"ball\""]).unwrap_err();
    assert!(
        e.contains("impact.support = \"ball\": it is the projectile"),
        "{e}"
    );
}

#[test]
fn spec_errors_name_the_key_and_value() {
    let err = |extra: &str, sets: &[&str]| load(extra, sets).unwrap_err();
    let base = "[impact]\nprojectile = \"ball\"\nglass = \"glass\"\n";
    assert!(
        err("[impact]\nprojectile = \"nope\"\nglass = \"glass\"\n", &[])
            .contains("impact.projectile = \"nope\": no body of that name (have: g, b, ball)")
    );
    assert!(err(base, &["impact.basalt=stone"])
        .contains("impact.basalt = \"stone\": no [materials.stone] table"));
    assert!(err(base, &["impact.damage_threshold=-1"])
        .contains("impact.damage_threshold must be > 0, got -1"));
    assert!(err(base, &["impact.every=0"]).contains("impact.every must be > 0, got 0"));
    assert!(err(base, &["impact.colour=1"]).contains("impact.colour: unknown key"));
    assert!(err(base, &["bodies.2.velocity=[1.0,0.0,-2000.0]"])
        .contains("must be non-zero along exactly one coordinate axis"));
    assert!(
        err(base, &["bodies.2.center=[0.0,0.0,0.012]"]).contains("inside the target's top face")
    );
    assert!(err(base, &["bodies.2.center=[0.0,0.05,0.014]"]).contains("misses the target"));
    assert!(err("[impact]\nprojectile = \"ball\"\n", &[]).contains("name the target materials"));
}

#[test]
fn history_csv_round_trip_and_wave_columns() {
    let scene = load("[impact]\nprojectile = \"ball\"\nglass = \"glass\"\n", &[]).unwrap();
    let spec = scene.impact.clone().unwrap();
    let records = vec![
        ImpactRecord::default(),
        ImpactRecord {
            time: 2.5e-6,
            crater: Crater {
                depth: 0.004,
                diameter: 0.011,
                rim_diameter: 0.0155,
            },
            zone: FailedZone {
                particles: 17,
                depth_basalt: 0.0065,
                depth_glass: 0.0072,
                radius_basalt: 0.0081,
                radius_glass: 0.0093,
                interface_length: 0.0311,
            },
            front_basalt: 0.0,
            front_glass: 0.009,
            damaged_basalt: 0,
            damaged_glass: 5,
            failed_target: 19,
        },
    ];
    let lattice = Lattice::of(&scene);
    let t = ImpactTracker {
        hole: HoleReference::new(&spec.geometry, &lattice, &[], |_| true),
        interface: None,
        lattice,
        x0: Vec::new(),
        target: Vec::new(),
        material: Vec::new(),
        waves: vec![WaveSpeeds {
            label: "glass",
            p: 6000.0,
            s: 3500.0,
        }],
        records: records.clone(),
        t_contact: None,
        projectile_particles: 0,
        projectile_mass: 0.0,
        projectile_exact_mass: None,
        plane: (0, 0.0, 1, true),
        next: 0.0,
        written: None,
        spec,
    };
    let dir = std::env::temp_dir().join(format!("brittle-impact-hist-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("impact.csv");
    t.write_csv(&p).unwrap();
    assert_eq!(read_history_csv(&p).unwrap(), records);
    // the glass P- and S-wave columns at t = 2.5 us, 2 us after the impact at 0.5 us
    let text = std::fs::read_to_string(&p).unwrap();
    let row: Vec<f64> = text
        .lines()
        .nth(2)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let col = |name: &str| {
        let k = HISTORY_HEADER.split(',').position(|c| c == name).unwrap();
        row[k]
    };
    assert!((col("time_after_impact_s") - 2e-6).abs() < 1e-15);
    assert!((col("p_wave_glass_m") - 0.012).abs() < 1e-12);
    assert!((col("s_wave_glass_m") - 0.007).abs() < 1e-12);
    assert!(
        col("p_wave_basalt_m").is_nan() && col("s_wave_basalt_m").is_nan(),
        "no basalt named: NaN wave columns"
    );
    assert_eq!(col("crater_rim_diameter_m"), 0.0155);
    assert_eq!(col("interface_failed_length_m"), 0.0311);
    assert_eq!(col("failed_zone_particles"), 17.0);
    // the summary: null for the unnamed basalt and the missing interface
    let summary = serde_json::to_value(t.summary(&[])).unwrap();
    assert_eq!(summary["crater_rim_diameter_m"], json!(0.0155));
    assert_eq!(summary["failed_zone_depth_glass_m"], json!(0.0072));
    assert_eq!(summary["failed_zone_radius_glass_m"], json!(0.0093));
    assert!(summary["failed_zone_depth_basalt_m"].is_null());
    assert!(summary["interface_failed_length_m"].is_null());
    assert!(summary.get("cavity_depth_m").is_none());
    assert_eq!(summary["impact"]["failed_zone_particles"], json!(17));
    assert!(summary["impact"].get("crater_particles").is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn csv_round_trip() {
    let dir = std::env::temp_dir().join(format!("brittle-impact-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let pts = vec![
        PlanePoint {
            lateral: -0.01,
            height: -0.002,
            damage: 0.25,
            failed: true,
            target: true,
        },
        PlanePoint {
            lateral: 0.003,
            height: 0.001,
            damage: 0.0,
            failed: false,
            target: false,
        },
    ];
    let p = dir.join("plane.csv");
    write_plane_csv(&p, &pts).unwrap();
    assert_eq!(read_plane_csv(&p).unwrap(), pts);
    std::fs::write(&p, "a,b\n1,2\n").unwrap();
    assert!(read_plane_csv(&p)
        .unwrap_err()
        .contains("is not the expected"));
    let _ = std::fs::remove_dir_all(&dir);
}
