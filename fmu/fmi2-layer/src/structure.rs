//! The `ModelStructure` dependencies, detected from the model's own equations.
//!
//! Each known is perturbed at a generic probe point (every start value moved by a different
//! positive amount, so structural zeros such as `Fa = 0` or a zero gain do not hide a
//! dependency), and an unknown depends on it exactly when its computed value changes. An unknown
//! that does not use a known is computed by the same floating-point operations from the same
//! inputs, so its bits cannot change: there are no false positives, and a false negative needs an
//! exact cancellation at the probe point (a test compares the result with dual-number
//! derivatives at other points).

use crate::model::{Causality, Initial, Model, ModelInfo, Variability, Variable, VariableType};

/// Dependencies of the three `ModelStructure` lists, as (unknown vr, known vrs), vrs ascending.
#[derive(Debug, Clone, PartialEq)]
pub struct Structure {
    /// `Outputs`.
    pub outputs: Vec<(u32, Vec<u32>)>,
    /// `Derivatives`.
    pub derivatives: Vec<(u32, Vec<u32>)>,
    /// `InitialUnknowns`.
    pub initial_unknowns: Vec<(u32, Vec<u32>)>,
}

/// A generic value near `start` for probe index `i` (deterministic, distinct per variable).
fn probe_value(start: f64, i: usize) -> f64 {
    let r = ((i as f64 + 1.0) * 0.618_033_988_749_895).fract();
    start + (0.05 + 0.1 * r) * (1.0 + start.abs())
}

fn changed(a: &[f64], b: &[f64], vr: u32) -> bool {
    a[vr as usize].to_bits() != b[vr as usize].to_bits()
}

/// The probe point: generic start values for every Real variable that has one, states
/// included. Integer variables (structural parameters, discrete by nature) keep their start value.
pub fn probe_point(info: &ModelInfo) -> Vec<f64> {
    info.variables
        .iter()
        .enumerate()
        .map(|(i, v)| match v.value_type {
            VariableType::Real => probe_value(v.start.unwrap_or(0.0), i),
            VariableType::Integer { .. } => v.start.unwrap_or(0.0),
        })
        .collect()
}

/// Another legal value of an Integer variable near `x` (`x + 1`, else `x − 1`), if it has one.
fn other_integer(v: &Variable, x: f64) -> Option<f64> {
    [x + 1.0, x - 1.0]
        .into_iter()
        .find(|&y| v.check_value(y).is_ok())
}

/// Compute the structure of model `M` set up as `setup`, with variable table `info`.
pub fn detect<M: Model>(setup: &M::Setup, info: &ModelInfo) -> Structure {
    let base = probe_point(info);
    let states = &info.states;
    let is_input = |vr: u32| {
        let v = &info.variables[vr as usize];
        v.causality == Causality::Input && !v.is_integer()
    };

    // Continuous time: knowns are the states and the inputs; parameters fixed at the probe.
    let model = M::configure(setup, &base).expect("the probe point is a valid parameter set");
    let eval = |values: &[f64]| {
        let mut v = values.to_vec();
        model.calculate(&mut v);
        v
    };
    let ct_knowns: Vec<u32> = (0..info.variables.len() as u32)
        .filter(|&vr| is_input(vr) || states.contains(&vr))
        .collect();
    let ct_base = eval(&base);
    let perturbed: Vec<(u32, Vec<f64>)> = ct_knowns
        .iter()
        .map(|&k| {
            let mut v = base.clone();
            v[k as usize] = probe_value(v[k as usize], k as usize + 7919);
            (k, eval(&v))
        })
        .collect();
    let deps_ct = |unknown: u32| -> Vec<u32> {
        perturbed
            .iter()
            .filter(|(_, v)| changed(&ct_base, v, unknown))
            .map(|(k, _)| *k)
            .collect()
    };

    // Initialization: knowns are inputs, parameters and exact non-parameter variables. A Real
    // known is moved to another generic value; an Integer to a neighbouring legal value (none:
    // it cannot change, so nothing depends on it).
    let init_eval = |values: &[f64]| {
        let mut v = values.to_vec();
        let m = M::configure(setup, &v).expect("the probe point is a valid parameter set");
        m.initialize(&mut v);
        m.calculate(&mut v);
        v
    };
    let init_knowns: Vec<u32> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            v.causality == Causality::Input
                || v.causality == Causality::Parameter
                || (v.initial == Some(Initial::Exact) && v.causality != Causality::Independent)
        })
        .map(|(i, _)| i as u32)
        .collect();
    let init_base = init_eval(&base);
    let init_perturbed: Vec<(u32, Vec<f64>)> = init_knowns
        .iter()
        .filter_map(|&k| {
            let mut v = base.clone();
            let var = &info.variables[k as usize];
            v[k as usize] = match var.value_type {
                VariableType::Real => probe_value(v[k as usize], k as usize + 104_729),
                VariableType::Integer { .. } => other_integer(var, v[k as usize])?,
            };
            Some((k, init_eval(&v)))
        })
        .collect();

    let outputs = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| (i as u32, deps_ct(i as u32)))
        .collect();
    let derivative_vrs = info.derivatives();
    let derivatives = derivative_vrs.iter().map(|&d| (d, deps_ct(d))).collect();

    // fmpy's exact set: outputs that are calculated, plus derivatives and states whose initial
    // is calculated.
    let mut initial: Vec<u32> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output && v.initial == Some(Initial::Calculated))
        .map(|(i, _)| i as u32)
        .collect();
    for (s, d) in states.iter().zip(&derivative_vrs) {
        for vr in [*s, *d] {
            let v = &info.variables[vr as usize];
            if v.initial == Some(Initial::Calculated) && !initial.contains(&vr) {
                initial.push(vr);
            }
        }
    }
    initial.sort_unstable();
    let initial_unknowns = initial
        .into_iter()
        .map(|u| {
            let deps = init_perturbed
                .iter()
                .filter(|(_, v)| changed(&init_base, v, u))
                .map(|(k, _)| *k)
                .collect();
            (u, deps)
        })
        .collect();
    debug_assert!(
        info.variables
            .iter()
            .all(|v| v.causality != Causality::Parameter || v.variability == Variability::Fixed)
    );
    Structure {
        outputs,
        derivatives,
        initial_unknowns,
    }
}

/// Check the detected continuous-time dependencies against exact dual-number derivatives at
/// `points` further generic points (probe point moved by `scale·k`, k = 1..=points): every
/// nonzero partial derivative must be a declared dependency, and every declared dependency must
/// have a nonzero derivative at some point. Returns a description of the first mismatch.
pub fn verify_with_duals<M: Model>(
    setup: &M::Setup,
    info: &ModelInfo,
    points: usize,
    scale: f64,
) -> Result<(), String> {
    use num_dual::Dual64;
    let s = detect::<M>(setup, info);
    let base = probe_point(info);
    let lists: Vec<&(u32, Vec<u32>)> = s.outputs.iter().chain(&s.derivatives).collect();
    let knowns: Vec<u32> = (0..info.variables.len() as u32)
        .filter(|&vr| {
            let v = &info.variables[vr as usize];
            (v.causality == Causality::Input && !v.is_integer()) || info.states.contains(&vr)
        })
        .collect();
    let mut seen_nonzero = vec![vec![false; knowns.len()]; lists.len()];
    for k in 1..=points {
        let mut point = base.clone();
        for (i, x) in point.iter_mut().enumerate() {
            let v = &info.variables[i];
            if (v.causality == Causality::Input && !v.is_integer())
                || info.states.contains(&(i as u32))
            {
                *x += scale * k as f64 * (((i * 7 + k * 13) % 11) as f64 / 11.0 - 0.4);
            }
        }
        let model = M::configure(setup, &point).map_err(|e| format!("probe point invalid: {e}"))?;
        for (ki, &known) in knowns.iter().enumerate() {
            let mut d: Vec<Dual64> = point.iter().map(|&x| Dual64::from(x)).collect();
            d[known as usize].eps = 1.0;
            model.calculate(&mut d);
            for (li, (unknown, deps)) in lists.iter().enumerate() {
                let partial = d[*unknown as usize].eps;
                let declared = deps.contains(&known);
                if partial != 0.0 {
                    seen_nonzero[li][ki] = true;
                    if !declared {
                        return Err(format!(
                            "`{}` has ∂/∂`{}` = {partial} but the dependency is not declared",
                            info.variables[*unknown as usize].name,
                            info.variables[known as usize].name
                        ));
                    }
                }
            }
        }
    }
    for (li, (unknown, deps)) in lists.iter().enumerate() {
        for (ki, &known) in knowns.iter().enumerate() {
            if deps.contains(&known) && !seen_nonzero[li][ki] {
                return Err(format!(
                    "`{}` declares a dependency on `{}` whose derivative was zero at every point",
                    info.variables[*unknown as usize].name, info.variables[known as usize].name
                ));
            }
        }
    }
    Ok(())
}
