//! Helpers to build unit tables and names from the joint kinds of a manipulator.

use crate::model::Unit;

/// `[kg, m, s, A, K, mol, cd, rad]` exponents of a named unit used by the faultpid FMUs.
pub fn unit(name: &'static str) -> Option<Unit> {
    let e: [i32; 8] = match name {
        "1" => [0, 0, 0, 0, 0, 0, 0, 0],
        "s" => [0, 0, 1, 0, 0, 0, 0, 0],
        "rad" => [0, 0, 0, 0, 0, 0, 0, 1],
        "m" => [0, 1, 0, 0, 0, 0, 0, 0],
        "rad/s" => [0, 0, -1, 0, 0, 0, 0, 1],
        "m/s" => [0, 1, -1, 0, 0, 0, 0, 0],
        "rad/s2" => [0, 0, -2, 0, 0, 0, 0, 1],
        "m/s2" => [0, 1, -2, 0, 0, 0, 0, 0],
        "N" => [1, 1, -2, 0, 0, 0, 0, 0],
        "N.m" => [1, 2, -2, 0, 0, 0, 0, 0],
        "kg" => [1, 0, 0, 0, 0, 0, 0, 0],
        "kg.m2" => [1, 2, 0, 0, 0, 0, 0, 0],
        "rad/m" => [0, -1, 0, 0, 0, 0, 0, 1],
        "m/rad" => [0, 1, 0, 0, 0, 0, 0, -1],
        "1/m" => [0, -1, 0, 0, 0, 0, 0, 0],
        "rad.s" => [0, 0, 1, 0, 0, 0, 0, 1],
        "m.s" => [0, 1, 1, 0, 0, 0, 0, 0],
        "N.m/rad" => [1, 2, -2, 0, 0, 0, 0, -1],
        "N/m" => [1, 0, -2, 0, 0, 0, 0, 0],
        "N.m.s/rad" => [1, 2, -1, 0, 0, 0, 0, -1],
        "N.s/m" => [1, 0, -1, 0, 0, 0, 0, 0],
        "N.m/(rad.s)" => [1, 2, -3, 0, 0, 0, 0, -1],
        "N/(m.s)" => [1, 0, -3, 0, 0, 0, 0, 0],
        "N.m/s" => [1, 2, -3, 0, 0, 0, 0, 0],
        "N/s" => [1, 1, -3, 0, 0, 0, 0, 0],
        "Hz" => [0, 0, -1, 0, 0, 0, 0, 0],
        _ => return None,
    };
    Some(Unit { name, exponents: e })
}

/// The units named in `names` (deduplicated, in first-use order); panics on an unknown name,
/// which is a programming error caught by every test that renders a model.
pub fn table<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<Unit> {
    let mut out: Vec<Unit> = Vec::new();
    for n in names {
        let u = all()
            .into_iter()
            .find(|u| u.name == n)
            .unwrap_or_else(|| panic!("unit `{n}` is not defined in fmi2_layer::units"));
        if !out.iter().any(|o| o.name == u.name) {
            out.push(u);
        }
    }
    out
}

fn all() -> Vec<Unit> {
    [
        "1",
        "s",
        "rad",
        "m",
        "rad/s",
        "m/s",
        "rad/s2",
        "m/s2",
        "N",
        "N.m",
        "kg",
        "kg.m2",
        "rad/m",
        "m/rad",
        "1/m",
        "rad.s",
        "m.s",
        "N.m/rad",
        "N/m",
        "N.m.s/rad",
        "N.s/m",
        "N.m/(rad.s)",
        "N/(m.s)",
        "N.m/s",
        "N/s",
        "Hz",
    ]
    .into_iter()
    .filter_map(unit)
    .collect()
}

/// The unit of `a/b` for two joint-coordinate units (`rad` or `m`) or two effort units
/// (`N.m` or `N`): `1` when equal.
pub fn ratio(a: &str, b: &str) -> &'static str {
    match (a, b) {
        _ if a == b => "1",
        ("rad", "m") => "rad/m",
        ("m", "rad") => "m/rad",
        ("rad/s", "m/s") => "rad/m",
        ("m/s", "rad/s") => "m/rad",
        ("N.m", "N") => "m",
        ("N", "N.m") => "1/m",
        _ => panic!("no unit for {a}/{b}"),
    }
}

/// The unit of a joint signal's rate of change (`rad` → `rad/s`, `N.m` → `N.m/s`, …).
pub fn per_second(unit: &str) -> &'static str {
    match unit {
        "rad" => "rad/s",
        "m" => "m/s",
        "rad/s" => "rad/s2",
        "m/s" => "m/s2",
        "N.m" => "N.m/s",
        "N" => "N/s",
        _ => panic!("no rate unit for {unit}"),
    }
}

/// Acceleration unit of a joint from its position unit.
pub fn acceleration(position: &str) -> &'static str {
    if position == "rad" { "rad/s2" } else { "m/s2" }
}

/// Gain units `(KP, KD, KI)` of a joint from its position unit.
pub fn gains(position: &str) -> [&'static str; 3] {
    if position == "rad" {
        ["N.m/rad", "N.m.s/rad", "N.m/(rad.s)"]
    } else {
        ["N/m", "N.s/m", "N/(m.s)"]
    }
}

/// Unit of the integral of a joint coordinate.
pub fn integral(position: &str) -> &'static str {
    if position == "rad" { "rad.s" } else { "m.s" }
}
