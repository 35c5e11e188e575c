//! The four figures of a simulation, in the manner of the paper's Figures 4–7:
//! joint positions with set-points, position errors, applied torques/forces, and fault signals.

use super::plots::{Figure, Panel, Series};
use crate::faults::ChannelGroup;
use crate::robot::Manipulator;
use crate::simulation::{Case, Trajectory, true_state};

/// Build the four figures for a trajectory of `case`; `label` goes into every title.
pub fn simulation_figures<R: Manipulator<N>, const N: usize>(
    case: &Case<R, N>,
    trajectory: &Trajectory<N>,
    label: &str,
) -> Vec<Figure> {
    let kinds = case.closed_loop.robot.joint_kinds();
    let times = &trajectory.times;
    let column = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
        times.iter().enumerate().map(|(i, &t)| (t, f(i))).collect()
    };
    let signals: Vec<_> = (0..trajectory.len())
        .map(|i| case.signals_at(trajectory, i))
        .collect();
    let q_ref = case.closed_loop.q_ref;

    let positions = (0..N)
        .map(|j| Panel {
            y_label: format!("q{} [{}]", j + 1, kinds[j].position_unit()),
            series: vec![
                Series {
                    label: format!("q{}", j + 1),
                    points: column(&|i| true_state(&q_ref, &trajectory.states[i]).0[j]),
                    dashed: false,
                },
                Series {
                    label: format!("q{}d", j + 1),
                    points: column(&|_| q_ref[j]),
                    dashed: true,
                },
            ],
        })
        .collect();
    let errors = (0..N)
        .map(|j| Panel {
            y_label: format!("q{} − q{}d [{}]", j + 1, j + 1, kinds[j].position_unit()),
            series: vec![Series {
                label: format!("error q{}", j + 1),
                points: column(&|i| trajectory.states[i][(j, 0)]),
                dashed: false,
            }],
        })
        .collect();
    let torques = (0..N)
        .map(|j| Panel {
            y_label: format!("u{} [{}]", j + 1, kinds[j].effort_unit()),
            series: vec![Series {
                label: format!("u{} applied", j + 1),
                points: column(&|i| signals[i].applied[j]),
                dashed: false,
            }],
        })
        .collect();
    let fault_groups: Vec<ChannelGroup> = ChannelGroup::ALL
        .into_iter()
        .filter(|g| {
            *g != ChannelGroup::Actuator
                || case.closed_loop.channels.has_actuator_faults()
                || trajectory.faults.iter().any(|p| p.column(2).amax() != 0.0)
        })
        .collect();
    let faults = (0..N)
        .map(|j| Panel {
            y_label: format!("φ on q{}", j + 1),
            series: fault_groups
                .iter()
                .map(|g| Series {
                    label: format!("φ{}{}", g.letter(), j + 1),
                    points: column(&|i| trajectory.faults[i][(j, g.column())]),
                    dashed: false,
                })
                .collect(),
        })
        .collect();

    let mut figures = motion_figures(label, positions, errors, torques);
    figures.push(Figure {
        name: "faults".into(),
        title: format!("Fault signals — {label}"),
        panels: faults,
    });
    figures
}

/// The three figures of a run's motion (file names `positions`, `errors`, `torques`), titled with
/// `label`: the set `simulate` draws (with the faults) and `fmu score --plots` draws.
pub fn motion_figures(
    label: &str,
    positions: Vec<Panel>,
    errors: Vec<Panel>,
    torques: Vec<Panel>,
) -> Vec<Figure> {
    vec![
        Figure {
            name: "positions".into(),
            title: format!("Joint positions — {label}"),
            panels: positions,
        },
        Figure {
            name: "errors".into(),
            title: format!("Positioning errors — {label}"),
            panels: errors,
        },
        Figure {
            name: "torques".into(),
            title: format!("Applied torque and forces — {label}"),
            panels: torques,
        },
    ]
}
