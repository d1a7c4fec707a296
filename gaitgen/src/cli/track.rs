//! `gaitgen track [SPEC] [--reference CYCLE.toml|TRIAL.mot [--grf GRF.mot [--loads LOADS]]]
//! [--controller ff|pd|ctc] [--cp C]
//! [--kp K --kd K] [--actuation full|joints] [--outputs DOF,...] [--weights W,NAME=W,...]
//! [--perturbation FX,FY,FZ] [--reactions feet|base] [--contact planar|spheres [--sole H,...]
//! [--given-spheres] [--fit-swarm P,I] [--reaction-gain K] [--reaction-weights WN,WT,WM]]
//! [--orthosis DEVICE.toml]
//! [--step S]
//! [--integrator trapezoidal|rk4|euler] [--duration S] [-o DIR]`: forward dynamics of the
//! model's floating phase tracking a gait cycle with every DOF actuated, or (`--actuation
//! joints`) with the joints only, the ground reactions those of the reference's inverse
//! dynamics, at the feet or on the base, or (`--contact`) those of contact models at the feet
//! evaluated at the simulated state, the sole or the spheres fitted first ([`crate::track`]).
//! With `--orthosis`, a device ([`crate::device`]): its parts' inertia in the model, its
//! spring-dampers passive forces in the plant, their torques reported apart from the
//! controller's (`device.NAME` columns, `orthosis.svg`, and per DOF in the summary); its bodies
//! of their own in the plant's model, left free (computed torque control of the subject's DOFs
//! with full actuation), embedded in the reference's, with their springs' misalignments and
//! forces (`spring.NAME.*` columns, `interaction.svg`, and per spring in the summary).
//!
//! The reference is a cycle file, or a trial's coordinates (`.mot` / `.sto`, read, filtered
//! and differentiated as `gaitgen id` does). Prints the RMS errors in the form of seed 001's
//! Table 4, or where the run failed; writes the simulated coordinates (`states.sto`, OpenSim's
//! storage format, the base's translations in OpenSim's frame as `gaitgen id` reads them), every sample's coordinates
//! and generalised forces against the reference (`tracking.csv`) and two plots. The output
//! folder is checked before the work; every file is rendered before the first is written, each
//! written atomically.

use std::io::{IsTerminal, Write};
use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};

use super::{CliError, TrackArgs, load, message, write_err};
use crate::contact::PlanarFoot;
use crate::contact::ReactionErrors;
use crate::cycle::{DEFAULT_CYCLE_PATH, DEFAULT_CYCLE_TOML};
use crate::device::{Device, DeviceError};
use crate::integrate::Method;
use crate::measured::{Frame, model_frame, to_model};
use crate::model::{Amount, Axis, DofOwner, Function, GeneralJoint, JointKind, Model, StepKind};
use crate::output::{check_dir, check_outputs, write_files};
use crate::plot::{Chart, Series, stacked_svg};
use crate::track::contact::reaction_frames;
use crate::track::{
    ContactLoads, Controller, DEFAULT_FLOATING, FootContact, InterpretedPlant, MAX_STEPS, Plant,
    Reactions, ReferenceMotion, TrackOptions, TrackRun, Underactuated, default_floating_model,
    joint_dofs, track,
};
use gaitgen_lab::storage::Storage;

pub const STATES: &str = "states.sto";
pub const TRACKING: &str = "tracking.csv";
pub const COORDINATES_PLOT: &str = "coordinates.svg";
pub const TORQUES_PLOT: &str = "torques.svg";
pub const ORTHOSIS_PLOT: &str = "orthosis.svg";
pub const INTERACTION_PLOT: &str = "interaction.svg";
/// Every file a run may write.
const OUTPUTS: [&str; 6] = [
    STATES,
    TRACKING,
    COORDINATES_PLOT,
    TORQUES_PLOT,
    ORTHOSIS_PLOT,
    INTERACTION_PLOT,
];

/// Runs of at least this many steps get a progress bar (on a terminal).
const PROGRESS_STEPS: usize = 2000;

fn integrator(text: &str) -> Result<Method, CliError> {
    Method::parse(text).ok_or_else(|| {
        message(format!(
            "--integrator `{text}`: give `trapezoidal`, `rk4` or `euler` (semi-implicit)"
        ))
    })
}

fn positive(name: &str, x: f64) -> Result<f64, CliError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(message(format!(
            "{name} must be a positive finite number, not {x}"
        )))
    }
}

/// What a caller of [`setup`] has already, in place of some of the options' texts (the
/// Python binding's objects).
#[derive(Clone, Debug, Default)]
pub struct Given {
    /// The model and how messages name it, instead of `args.spec` (and its scaling).
    pub model: Option<(Model, String)>,
    /// A cycle's origin and TOML text, instead of `args.reference`.
    pub cycle: Option<(String, String)>,
    /// One weight per output, instead of `args.weights`' text.
    pub weights: Option<Vec<f64>>,
}

/// A tracking run set up from `gaitgen track`'s options: the plant's model and its name, the
/// reference and its origin, the plant (with the device's elements and springs, the contact
/// models fitted), the controller, the integration's options, the device, the DOFs it acts
/// across, and a note on the contact models' fit.
pub struct Setup {
    pub model: Model,
    pub model_name: String,
    pub origin: String,
    pub plant: InterpretedPlant,
    pub reference: ReferenceMotion,
    pub controller: Controller,
    pub options: TrackOptions,
    pub device: Option<Device>,
    pub device_dofs: Vec<usize>,
    pub note: Option<String>,
}

/// Everything `gaitgen track` does before the simulation, from its options (`args`; its
/// `output` is not looked at) and what `given` has already; every option checked against the
/// others. One set-up for the command and the Python binding's `track`.
pub fn setup(args: &TrackArgs, given: Given) -> Result<Setup, CliError> {
    let method = integrator(&args.integrator)?;
    let step = positive("--step", args.step)?;
    super::check_samples(args.samples, 2, 100_000)?;
    let (model, model_name) = match (given.model, &args.spec) {
        (Some(given), _) => given,
        (None, Some(spec)) => (load(spec, args.scale)?, spec.display().to_string()),
        (None, None) => {
            let model = default_floating_model().map_err(|e| message(e.to_string()))?;
            let model = match (args.scale.mass, args.scale.height, model.body) {
                (None, None, _) | (_, _, None) => model,
                (mass, height, Some(body)) => model
                    .scaled(mass.unwrap_or(body.mass), height.unwrap_or(body.height))
                    .map_err(|e| message(format!("{DEFAULT_FLOATING}: {e}")))?,
            };
            let name = match (args.scale.mass, args.scale.height) {
                (None, None) => DEFAULT_FLOATING.to_string(),
                _ => match model.body {
                    Some(b) => {
                        format!("{DEFAULT_FLOATING} scaled to {} kg, {} m", b.mass, b.height)
                    }
                    None => DEFAULT_FLOATING.to_string(),
                },
            };
            (model, name)
        }
    };
    // The device's parts join the model the plant and the reference's inverse dynamics use;
    // its bodies join the plant's as segments of their own, and the reference's as parts of
    // the segments they run beside (the device embedded).
    let (model, reference_model, model_name, device) = match &args.orthosis {
        Some(path) => {
            let device = Device::read_file(path, &model).map_err(|e| match e {
                DeviceError::Located(e) => CliError::from(e),
                DeviceError::Message(m) => message(m),
            })?;
            let bodies = if device.bodies.is_empty() {
                String::new()
            } else {
                format!(
                    ", {} bodies of its own on {} springs",
                    device.bodies.len(),
                    device.springs.len()
                )
            };
            let name = format!(
                "{model_name} with the device `{}` ({:.3} kg in {} parts{bodies}, {} joint \
                 elements)",
                device.name,
                device.mass(),
                device.attachments.len(),
                device.elements.elements.len()
            );
            (
                device.apply(&model),
                device.embedded(&model),
                name,
                Some(device),
            )
        }
        None => (model.clone(), model, model_name, None),
    };
    // A device's bodies are left to their own dynamics.
    let free = device.as_ref().map_or(Vec::new(), Device::body_dofs);
    let controller = match args.controller.as_str() {
        "ff" => Controller::Feedforward,
        "pd" => Controller::seed_pd(
            &model,
            positive("--kp", args.kp)?,
            positive("--kd", args.kd)?,
        ),
        "ctc" => Controller::computed_torque(positive("--cp", args.cp)?),
        other => {
            return Err(message(format!(
                "--controller `{other}`: give `ff` (computed feedforward), `pd` (PD with \
                 feedforward) or `ctc` (computed torque control)"
            )));
        }
    };
    let controller = actuation(args, &model, controller, &free, given.weights.as_deref())?;
    let contact = contact_settings(args)?;
    let cutoff = super::id::parse_cutoff(&args.cutoff)?;
    let mut plant =
        InterpretedPlant::new(&model).map_err(|e| message(format!("{model_name}: {e}")))?;
    if let Some(device) = &device {
        plant = plant
            .with_elements(device.elements.clone())
            .and_then(|p| p.with_springs(device.springs.clone()))
            .map_err(|e| message(format!("{model_name}: {e}")))?;
    }
    // The subject's DOFs the device acts across (a device's bodies' own are free).
    let device_dofs = device
        .as_ref()
        .map_or(Vec::new(), |d| d.spanned_dofs(&model));
    if args.loads.is_some() && args.grf.is_none() {
        return Err(message(
            "--loads names the force sets of a --grf file: give --grf too".to_string(),
        ));
    }
    let reference_path = match given.cycle {
        Some(_) => None,
        None => args.reference.as_ref(),
    };
    let (origin, reference) = match reference_path {
        Some(path) if is_storage(path) => {
            let shown = path.display().to_string();
            let reference = ReferenceMotion::from_trial(&reference_model, path, cutoff)
                .map_err(|e| message(e.to_string()))?;
            let reference = match &args.grf {
                None => reference,
                Some(grf) => {
                    let request = crate::measured::Request {
                        spec: model_name.clone(),
                        coordinates: path.clone(),
                        grf: Some(grf.clone()),
                        loads: args.loads.clone(),
                        coordinate_map: None,
                        phase: None,
                        cutoff,
                        from: None,
                        to: None,
                        frame: None,
                        method: crate::measured::Method::Distributed,
                    };
                    let analysis = crate::measured::run(&reference_model, &request)
                        .map_err(|e| message(e.to_string()))?;
                    reference
                        .with_measured_reactions(&reference_model, &analysis.results)
                        .map_err(|e| message(format!("{}: {e}", grf.display())))?
                }
            };
            (shown, reference)
        }
        _ if args.grf.is_some() => {
            return Err(message(
                "--grf gives a trial's ground reactions: give the trial's coordinates (.mot or \
                 .sto) as --reference (a cycle carries its own reactions)"
                    .to_string(),
            ));
        }
        other => {
            let (origin, text) = match (other, given.cycle) {
                (_, Some(cycle)) => cycle,
                (Some(path), None) => {
                    let shown = path.display().to_string();
                    if path.is_dir() {
                        return Err(message(format!(
                            "{shown}: a folder; the reference is a cycle file (.toml) or a \
                             trial's coordinates (.mot or .sto)"
                        )));
                    }
                    let text = std::fs::read_to_string(path)
                        .map_err(|e| message(format!("cannot read {shown}: {e}")))?;
                    (shown, text)
                }
                (None, None) => (
                    DEFAULT_CYCLE_PATH.to_string(),
                    DEFAULT_CYCLE_TOML.to_string(),
                ),
            };
            let (_, motion) = crate::cycle::load(&origin, &text, &reference_model)?;
            let reference = ReferenceMotion::from_cycle(&reference_model, &motion, args.samples)
                .map_err(|e| message(format!("{origin}: {e}")))?;
            (origin, reference)
        }
    };
    let reference = match &device {
        Some(device) => device
            .reference(&model, reference)
            .map_err(|e| message(format!("{origin}: {e}")))?,
        None => reference,
    };
    if let Controller::Underactuated(c) = &controller
        && c.reactions() == Reactions::Feet
        && reference.loads() != plant.loads()
    {
        return Err(message(format!(
            "{origin}: a trial's coordinates carry no ground reactions to apply at the feet; \
             give its measured reactions with --grf, or `--reactions base` (the reactions from \
             the inverse dynamics imposed on the base)"
        )));
    }
    let mut sole_note = None;
    if let Some(settings) = &contact {
        if plant.loads() == 0 {
            return Err(message(format!(
                "{model_name}: --contact needs loaded segments (the feet) in the floating \
                 phase's `loads`"
            )));
        }
        let Controller::Underactuated(c) = &controller else {
            return Err(message(
                "--contact applies to `--actuation joints` only".to_string(),
            ));
        };
        let (contacts, note) = contact_models(settings, &model, &mut plant, c.base(), &reference)
            .map_err(|e| message(format!("{origin}: {e}")))?;
        plant = plant
            .with_contact(contacts)
            .map_err(|e| message(format!("{model_name}: {e}")))?;
        sole_note = note;
    }
    let mut options = TrackOptions::new(&reference, step);
    options.method = method;
    let reference_span = reference.end() - reference.start();
    if let Some(d) = args.duration {
        options.duration = positive("--duration", d)?;
        if d > reference_span * (1.0 + 1e-9) {
            return Err(message(format!(
                "--duration {d} s: longer than the reference, which spans {reference_span} s \
                 (from {start} s); give at most {reference_span} s, or leave --duration out for \
                 all of it",
                start = reference.start()
            )));
        }
    }
    let steps = options.steps(&reference);
    let span = options.duration.min(reference_span);
    if steps > MAX_STEPS {
        return Err(message(format!(
            "--step {step:e}: {steps} steps for {span} s; at most {MAX_STEPS} are recorded, so \
             give a larger step or a shorter --duration"
        )));
    }
    if steps == 0 {
        return Err(message(format!(
            "--step {step}: longer than the {span} s to simulate; give a smaller step"
        )));
    }
    Ok(Setup {
        model,
        model_name,
        origin,
        plant,
        reference,
        controller,
        options,
        device,
        device_dofs,
        note: sole_note,
    })
}

pub(super) fn run(args: &TrackArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let inputs: Vec<&Path> = args
        .spec
        .as_deref()
        .into_iter()
        .chain(args.reference.as_deref())
        .chain(args.orthosis.as_deref())
        .collect();
    check_dir(&args.output, &inputs)?;
    check_outputs(&args.output, &OUTPUTS, &inputs)?;
    let Setup {
        model,
        model_name,
        origin,
        mut plant,
        reference,
        controller,
        options,
        device,
        device_dofs,
        note: sole_note,
    } = setup(args, Given::default())?;
    let steps = options.steps(&reference);
    let springs = device.as_ref().map_or(Vec::new(), |d| d.springs.clone());
    let terminal = std::io::stderr().is_terminal();
    let bar = (terminal && steps >= PROGRESS_STEPS).then(|| {
        let bar = ProgressBar::new(1000);
        if let Ok(style) = ProgressStyle::with_template("{bar:30} {percent}% simulated {eta}") {
            bar.set_style(style);
        }
        bar
    });
    let run = track(
        &model,
        &mut plant,
        &reference,
        &controller,
        &options,
        |fraction| {
            if let Some(bar) = &bar {
                bar.set_position((fraction * 1000.0) as u64);
            }
        },
    )
    .map_err(|e| message(e.to_string()))?;
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    // The springs' misalignments and forces along the run.
    let interaction =
        crate::device::springs::interaction(&model, &springs, &run.q, &run.qd).unwrap_or_default();
    let mut files = vec![
        (STATES, states(&model, &run)?),
        (
            TRACKING,
            tracking_csv(
                &model,
                &run,
                matches!(controller, Controller::Underactuated(_)),
                &device_dofs,
                &springs,
                &interaction,
            ),
        ),
        (COORDINATES_PLOT, plot(&model, &run, false)?),
        (TORQUES_PLOT, plot(&model, &run, true)?),
    ];
    if !device_dofs.is_empty() {
        files.push((ORTHOSIS_PLOT, device_plot(&model, &run, &device_dofs)?));
    }
    if !springs.is_empty() {
        files.push((
            INTERACTION_PLOT,
            interaction_plot(&run, &springs, &interaction)?,
        ));
    }
    let paths = write_files(&args.output, &files, &inputs)?;
    if let Some(note) = &sole_note {
        writeln!(out, "{note}").map_err(write_err)?;
    }
    let summary = summary(&model_name, &origin, &controller, &options, &run);
    write!(out, "{summary}").map_err(write_err)?;
    if !device_dofs.is_empty() {
        write!(out, "{}", device_summary(&model, &run, &device_dofs)).map_err(write_err)?;
    }
    if !springs.is_empty() {
        write!(out, "{}", interaction_summary(&springs, &interaction)).map_err(write_err)?;
    }
    let paths: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    writeln!(out, "wrote {}", paths.join(", ")).map_err(write_err)
}

/// `--actuation`, and with `joints` the underactuated controller from `--outputs`,
/// `--weights` and `--perturbation` (refused with full actuation).
fn actuation(
    args: &TrackArgs,
    model: &Model,
    full: Controller,
    free: &[usize],
    weight_values: Option<&[f64]>,
) -> Result<Controller, CliError> {
    match args.actuation.as_str() {
        "full" => {
            let given = [
                ("--outputs", args.outputs.is_some()),
                (
                    "--weights",
                    args.weights.is_some() || weight_values.is_some(),
                ),
                ("--perturbation", args.perturbation.is_some()),
                ("--reactions", args.reactions.is_some()),
                ("--contact", args.contact.is_some()),
                ("--sole", args.sole.is_some()),
                ("--given-spheres", args.given_spheres),
                ("--fit-swarm", args.fit_swarm.is_some()),
                ("--reaction-gain", args.reaction_gain.is_some()),
                ("--reaction-weights", args.reaction_weights.is_some()),
            ];
            match (given.iter().find(|(_, g)| *g), &full) {
                (Some((name, _)), _) => Err(message(format!(
                    "{name} applies to `--actuation joints` only"
                ))),
                (None, _) if free.is_empty() => Ok(full),
                // A device's bodies: the subject's DOFs under computed torque control, the
                // bodies' left free.
                (None, Controller::ComputedTorque { cp, .. }) => {
                    Underactuated::new(model, true, free, None, None, *cp, [0.0; 3])
                        .map(Controller::Underactuated)
                        .map_err(|e| message(format!("--orthosis: {e}")))
                }
                (None, _) => Err(message(format!(
                    "--controller {}: a device's bodies are left to their own dynamics, which \
                     only computed torque control (`--controller ctc`) does (feedforward and PD \
                     would drive them too)",
                    args.controller
                ))),
            }
        }
        "joints" => {
            let Controller::ComputedTorque { cp, .. } = full else {
                return Err(message(format!(
                    "--actuation joints is computed torque control: give `--controller ctc`, not `{}`",
                    args.controller
                )));
            };
            let contact = contact_settings(args)?;
            // `reactions` among the outputs: the contact models' reaction components.
            let (outputs_text, with_reactions) = match args.outputs.as_deref() {
                Some(text) if text.split(',').any(|x| x.trim() == "reactions") => {
                    let rest: Vec<&str> = text
                        .split(',')
                        .map(str::trim)
                        .filter(|x| *x != "reactions")
                        .collect();
                    (Some(rest.join(",")), true)
                }
                other => (other.map(str::to_string), false),
            };
            if with_reactions && contact.is_none() {
                return Err(message(
                    "--outputs `reactions`: the ground-reaction outputs are the contact models'; \
                     give --contact"
                        .to_string(),
                ));
            }
            if !with_reactions {
                for (name, given) in [
                    ("--reaction-gain", args.reaction_gain.is_some()),
                    ("--reaction-weights", args.reaction_weights.is_some()),
                ] {
                    if given {
                        return Err(message(format!(
                            "{name} applies to `reactions` among --outputs only"
                        )));
                    }
                }
            }
            if outputs_text.as_deref() == Some("") {
                return Err(message(
                    "--outputs `reactions`: give the coordinates too, e.g. `all,reactions`"
                        .to_string(),
                ));
            }
            let weights = match (args.weights.as_deref(), weight_values) {
                (Some(text), _) => Some(WeightsArg::Text(text)),
                (None, Some(values)) => Some(WeightsArg::Values(values)),
                (None, None) => None,
            };
            let c = underactuated(
                model,
                cp,
                outputs_text.as_deref(),
                weights,
                args.perturbation.as_deref(),
                args.reactions.as_deref(),
                free,
            )?;
            let c = match contact {
                Some(_) => c.with_reactions(Reactions::Contact),
                None => c,
            };
            let c = if with_reactions {
                let weights = match args.reaction_weights.as_deref() {
                    None => [1e-3, 1e-2, 1e-2],
                    Some(text) => {
                        let values: Vec<f64> = text
                            .split(',')
                            .filter_map(|x| x.trim().parse::<f64>().ok())
                            .filter(|w| w.is_finite() && *w > 0.0)
                            .collect();
                        match <[f64; 3]>::try_from(values.as_slice()) {
                            Ok(w) if text.split(',').count() == 3 => w,
                            _ => {
                                return Err(message(format!(
                                    "--reaction-weights `{text}`: give three positive finite \
                                     numbers WN,WT,WM"
                                )));
                            }
                        }
                    }
                };
                let gain = positive("--reaction-gain", args.reaction_gain.unwrap_or(1e3))?;
                let loads = crate::dynamics::forward::floating_plan(model)
                    .map(|(_, plan, _)| plan.loaded.len())
                    .unwrap_or(0);
                c.with_reaction_outputs(loads, weights, gain)
                    .map_err(|e| message(format!("--outputs `reactions`: {e}")))?
            } else {
                c
            };
            Ok(Controller::Underactuated(c))
        }
        other => Err(message(format!(
            "--actuation `{other}`: give `full` (every DOF, the base's included) or `joints` \
             (the joint DOFs only)"
        ))),
    }
}

/// What `--contact`, `--sole` and `--fit-swarm` ask for.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactSettings {
    /// The planar foot: its sole's heights given, or fitted by a swarm of this many
    /// particles and iterations.
    Planar {
        sole: Option<Vec<f64>>,
        swarm: (usize, u64),
    },
    /// Spheres on each foot: the given ones, or fitted by a swarm of this many particles and
    /// iterations.
    Spheres { given: bool, swarm: (usize, u64) },
}

/// `--contact`, `--sole`, `--given-spheres`, `--fit-swarm` checked against each other and
/// `--reactions`; `None` without `--contact`.
fn contact_settings(args: &TrackArgs) -> Result<Option<ContactSettings>, CliError> {
    let Some(kind) = args.contact.as_deref() else {
        for (name, given, what) in [
            ("--sole", args.sole.is_some(), "planar"),
            ("--given-spheres", args.given_spheres, "spheres"),
            ("--fit-swarm", args.fit_swarm.is_some(), "planar|spheres"),
        ] {
            if given {
                return Err(message(format!(
                    "{name} applies to `--contact {what}` only"
                )));
            }
        }
        return Ok(None);
    };
    if args.reactions.is_some() {
        return Err(message(
            "--reactions and --contact both say where the ground reactions come from: give one"
                .to_string(),
        ));
    }
    let swarm = fit_swarm(args.fit_swarm.as_deref())?;
    match kind {
        "planar" => {
            if args.given_spheres {
                return Err(message(
                    "--given-spheres applies to `--contact spheres` only".to_string(),
                ));
            }
            let sole = match args.sole.as_deref() {
                None => None,
                Some(text) => {
                    let heights: Vec<f64> = text
                        .split(',')
                        .map(|x| x.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
                        .collect::<Option<_>>()
                        .ok_or_else(|| {
                            message(format!(
                                "--sole `{text}`: give finite heights in m, comma-separated"
                            ))
                        })?;
                    if heights.len() < 2 {
                        return Err(message(format!(
                            "--sole `{text}`: give at least two heights"
                        )));
                    }
                    Some(heights)
                }
            };
            if sole.is_some() && args.fit_swarm.is_some() {
                return Err(message(
                    "--fit-swarm sets the sole's fit, which --sole skips: give one".to_string(),
                ));
            }
            Ok(Some(ContactSettings::Planar { sole, swarm }))
        }
        "spheres" => {
            if args.sole.is_some() {
                return Err(message(
                    "--sole applies to `--contact planar` only".to_string(),
                ));
            }
            if args.given_spheres && args.fit_swarm.is_some() {
                return Err(message(
                    "--fit-swarm sets the spheres' fit, which --given-spheres skips: give one"
                        .to_string(),
                ));
            }
            Ok(Some(ContactSettings::Spheres {
                given: args.given_spheres,
                swarm,
            }))
        }
        other => Err(message(format!(
            "--contact `{other}`: give `planar` (the seed's volumetric foot, eq. 18) or \
             `spheres` (Hunt-Crossley spheres at heel and forefoot)"
        ))),
    }
}

/// `--fit-swarm P,I` (default 40,200).
fn fit_swarm(text: Option<&str>) -> Result<(usize, u64), CliError> {
    let Some(text) = text else {
        return Ok((40, 200));
    };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    match parts[..] {
        [p, i] => match (p.parse::<usize>(), i.parse::<u64>()) {
            (Ok(p), Ok(i)) if (2..=10_000).contains(&p) && (1..=1_000_000).contains(&i) => {
                Ok((p, i))
            }
            _ => Err(message(format!(
                "--fit-swarm `{text}`: give PARTICLES (2 to 10 000) and ITERATIONS (1 to \
                 1 000 000) as whole numbers"
            ))),
        },
        _ => Err(message(format!(
            "--fit-swarm `{text}`: give PARTICLES,ITERATIONS"
        ))),
    }
}

/// The contact models of every loaded segment, and for a fitted sole or set of spheres the
/// line that reports it. Fitted to each foot's own reaction where the reference carries one
/// per foot (a cycle, a trial with `--grf`: the seed's pre-process), else one model for both
/// feet to the whole reaction.
fn contact_models(
    settings: &ContactSettings,
    model: &Model,
    plant: &mut InterpretedPlant,
    base: &[usize],
    reference: &ReferenceMotion,
) -> Result<(ContactLoads, Option<String>), String> {
    let feet = plant.loads();
    let given = match settings {
        ContactSettings::Planar {
            sole: Some(heights),
            ..
        } => {
            let fit = crate::track::contact::seed_sole_fit(2, 1);
            let foot = PlanarFoot::new(heights, fit.heel, fit.toe, fit.params)
                .map_err(|e| format!("--sole: {e}"))?;
            Some(FootContact::Planar(foot))
        }
        ContactSettings::Spheres { given: true, .. } => Some(FootContact::Spheres(
            crate::track::contact::default_spheres().map_err(|e| e.to_string())?,
        )),
        _ => None,
    };
    if let Some(contact) = given {
        return Ok((ContactLoads::new(model, vec![contact; feet]), None));
    }
    let swarm = match settings {
        ContactSettings::Planar { swarm, .. } | ContactSettings::Spheres { swarm, .. } => *swarm,
    };
    let probe = ContactLoads::new(model, Vec::new());
    let every = reference.samples().div_ceil(50).max(1);
    let names: Vec<String> = model
        .phases
        .iter()
        .find(|p| p.kind == crate::spec::PhaseKind::Floating)
        .map(|p| {
            p.supports
                .iter()
                .map(|&b| model.segments[b].name.clone())
                .collect()
        })
        .unwrap_or_default();
    // Per foot where the reference has each foot's reaction, else both feet together.
    let per_foot = crate::track::contact::foot_frames(plant, &probe, reference, every);
    let fitted: Vec<(FootContact, String, ReactionErrors)> = match &per_foot {
        Some(frames) => frames
            .iter()
            .map(|f| fit_foot(settings, swarm, FitFrames::One(f)))
            .collect::<Result<_, _>>()?,
        None => {
            let frames = reaction_frames(plant, &probe, base, reference, every)
                .map_err(|e| e.to_string())?;
            let one = fit_foot(settings, swarm, FitFrames::Both(&frames))?;
            vec![one; feet]
        }
    };
    let frames = reference.samples().div_ceil(every);
    let what = match settings {
        ContactSettings::Planar { .. } => "sole",
        ContactSettings::Spheres { .. } => "spheres",
    };
    let against = |e: &ReactionErrors| {
        format!(
            "RMS against the inverse-dynamics reaction: normal {:.1} N, tangential {:.1} N, \
             moment {:.1} N m",
            e.normal, e.tangential, e.moment
        )
    };
    let note = match &per_foot {
        None => {
            let (_, shape, e) = &fitted[0];
            format!(
                "fitted {what} (both feet; {frames} frames, swarm {}x{}): {shape}; {}",
                swarm.0,
                swarm.1,
                against(e)
            )
        }
        Some(_) => {
            let each: Vec<String> = fitted
                .iter()
                .zip(&names)
                .map(|((_, shape, e), name)| format!("{name}: {shape}; {}", against(e)))
                .collect();
            format!(
                "fitted {what} (each foot to its own reaction; {frames} frames, swarm {}x{}): {}",
                swarm.0,
                swarm.1,
                each.join("; ")
            )
        }
    };
    let models = fitted.into_iter().map(|(c, _, _)| c).collect();
    Ok((ContactLoads::new(model, models), Some(note)))
}

/// What a contact model is fitted to: one foot's frames and reactions, or both feet's frames
/// and their whole reaction.
enum FitFrames<'a> {
    One(&'a [crate::contact::FootFrame]),
    Both(&'a [crate::contact::FeetFrame]),
}

/// One fit of `--contact` (the sole's heights or the spheres), with the text that describes
/// the result and its errors.
fn fit_foot(
    settings: &ContactSettings,
    swarm: (usize, u64),
    frames: FitFrames<'_>,
) -> Result<(FootContact, String, ReactionErrors), String> {
    let ground = crate::contact::Ground::default();
    let error = |e: crate::contact::FitError| e.to_string();
    match settings {
        ContactSettings::Planar { .. } => {
            let fit = crate::track::contact::seed_sole_fit(swarm.0, swarm.1);
            let fitted = match frames {
                FitFrames::One(f) => crate::contact::fit_planar_sole(f, &ground, &fit),
                FitFrames::Both(f) => crate::contact::fit_planar_soles(f, &ground, &fit),
            }
            .map_err(|e| format!("the sole fit: {}", error(e)))?;
            let heights: Vec<String> = fitted.heights.iter().map(|h| format!("{h:.4}")).collect();
            let shape = format!(
                "heights {} m from {} to {} m along the foot",
                heights.join(","),
                fit.heel,
                fit.toe
            );
            Ok((FootContact::Planar(fitted.foot), shape, fitted.errors))
        }
        ContactSettings::Spheres { .. } => {
            let fit = crate::track::contact::seed_sphere_fit(swarm.0, swarm.1);
            let fitted = match frames {
                FitFrames::One(f) => crate::contact::fit_spheres(f, &ground, &fit),
                FitFrames::Both(f) => crate::contact::fit_feet_spheres(f, &ground, &fit),
            }
            .map_err(|e| format!("the spheres' fit: {}", error(e)))?;
            let spheres: Vec<String> = fitted
                .spheres
                .iter()
                .map(|s| {
                    let c = s.centre;
                    format!("({:.3}, {:.3}, {:.3}) r {:.3}", c.x, c.y, c.z, s.radius)
                })
                .collect();
            let normal = fitted.spheres[0].normal;
            let shape = format!(
                "centres and radii (m, foot frame) {}; Hunt-Crossley {:.3e} N/m^{}, \
                 dissipation {:.3} s/m",
                spheres.join(", "),
                normal.stiffness,
                normal.exponent,
                normal.dissipation
            );
            Ok((FootContact::Spheres(fitted.spheres), shape, fitted.errors))
        }
    }
}

/// The weights of the least squares: the text of `--weights`, or one value per output.
#[derive(Clone, Copy, Debug)]
pub enum WeightsArg<'a> {
    Text(&'a str),
    Values(&'a [f64]),
}

/// The underactuated control of `--actuation joints` from the texts of `--outputs` (default
/// `joints`), `--weights`, `--perturbation` and `--reactions` (default `feet`) as the command
/// reads them, with `C_P = cp`, the DOFs `free` (a device's bodies') neither actuated nor
/// tracked (also what the Python binding's `track` reads).
pub fn underactuated(
    model: &Model,
    cp: f64,
    outputs_text: Option<&str>,
    weights_arg: Option<WeightsArg<'_>>,
    perturbation_text: Option<&str>,
    reactions: Option<&str>,
    free: &[usize],
) -> Result<Underactuated, CliError> {
    let outputs = outputs(model, outputs_text.unwrap_or("joints"), free)?;
    let weights = match weights_arg {
        Some(WeightsArg::Text(text)) => Some(weights(text, &outputs)?),
        Some(WeightsArg::Values(w)) => Some(w.to_vec()),
        None => None,
    };
    let perturbation = match perturbation_text {
        Some(text) => perturbation(text)?,
        None => [0.0; 3],
    };
    let reactions = reactions.unwrap_or("feet");
    let reactions = Reactions::parse(reactions).ok_or_else(|| {
        message(format!(
            "--reactions `{reactions}`: give `feet` (each foot's reaction applied to it) or \
             `base` (the reactions' generalised forces imposed on the base)"
        ))
    })?;
    Ok(Underactuated::new(
        model,
        false,
        free,
        Some(&outputs),
        weights.as_deref(),
        cp,
        perturbation,
    )
    .map_err(|e| message(format!("--actuation joints: {e}")))?
    .with_reactions(reactions))
}

/// The names of `--outputs`: DOF names, `joints`, `all`, `-NAME`; in order, each once; the
/// DOFs `free` (a device's bodies') left out of `joints` and `all`.
fn outputs(model: &Model, text: &str, free: &[usize]) -> Result<Vec<String>, CliError> {
    let mut names: Vec<String> = Vec::new();
    let add = |names: &mut Vec<String>, name: &str| {
        if !names.iter().any(|n| n == name) {
            names.push(name.to_string());
        }
    };
    for item in text.split(',').map(str::trim) {
        match item {
            "" => {
                return Err(message(format!(
                    "--outputs `{text}`: an empty entry; give DOF names separated by commas"
                )));
            }
            "joints" => {
                for d in joint_dofs(model).into_iter().filter(|d| !free.contains(d)) {
                    add(&mut names, &model.dofs[d].name);
                }
            }
            "all" => {
                for d in moved(model).into_iter().filter(|d| !free.contains(d)) {
                    add(&mut names, &model.dofs[d].name);
                }
            }
            _ => match item.strip_prefix('-') {
                Some(name) => {
                    let Some(k) = names.iter().position(|n| n == name) else {
                        return Err(message(format!(
                            "--outputs: `-{name}` leaves out a DOF not listed before it"
                        )));
                    };
                    names.remove(k);
                }
                None => {
                    if !model.dofs.iter().any(|d| d.name == item) {
                        return Err(message(format!("--outputs: the model has no DOF `{item}`")));
                    }
                    if names.iter().any(|n| n == item) {
                        return Err(message(format!("--outputs: `{item}` is listed twice")));
                    }
                    names.push(item.to_string());
                }
            },
        }
    }
    Ok(names)
}

/// `--weights`: `NAME=W` per output, a bare `W` for the others (default 1).
fn weights(text: &str, outputs: &[String]) -> Result<Vec<f64>, CliError> {
    let number = |x: &str| -> Result<f64, CliError> {
        match x.trim().parse::<f64>() {
            Ok(w) if w.is_finite() && w > 0.0 => Ok(w),
            _ => Err(message(format!(
                "--weights: `{x}` is not a positive finite number"
            ))),
        }
    };
    let mut rest = 1.0;
    let mut named: Vec<(usize, f64)> = Vec::new();
    for item in text.split(',').map(str::trim) {
        match item.split_once('=') {
            Some((name, w)) => {
                let Some(k) = outputs.iter().position(|o| o == name.trim()) else {
                    return Err(message(format!(
                        "--weights: `{}` is not one of the outputs",
                        name.trim()
                    )));
                };
                named.push((k, number(w)?));
            }
            None => rest = number(item)?,
        }
    }
    let mut w = vec![rest; outputs.len()];
    for (k, x) in named {
        w[k] = x;
    }
    Ok(w)
}

/// `--perturbation FX,FY,FZ`.
fn perturbation(text: &str) -> Result<[f64; 3], CliError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let values: Vec<f64> = parts
        .iter()
        .filter_map(|x| x.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect();
    match <[f64; 3]>::try_from(values.as_slice()) {
        Ok(f) if parts.len() == 3 => Ok(f),
        _ => Err(message(format!(
            "--perturbation `{text}`: give three finite numbers FX,FY,FZ (N, ground frame)"
        ))),
    }
}

/// A trial's coordinates (OpenSim storage) rather than a cycle file.
fn is_storage(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("mot") || e.eq_ignore_ascii_case("sto"))
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Trapezoidal => "trapezoidal",
        Method::Rk4 => "rk4",
        Method::SemiImplicitEuler => "semi-implicit Euler",
    }
}

/// The report: what ran, then the Table 4 row or the failure.
fn summary(
    model: &str,
    reference: &str,
    controller: &Controller,
    options: &TrackOptions,
    run: &TrackRun,
) -> String {
    let mut s = format!(
        "{model}, tracking {reference} with {controller}: {} steps of {} s, {}\n",
        run.times.len() - 1,
        options.step,
        method_name(options.method),
    );
    let headers = crate::track::TrackErrors::HEADERS;
    let widths: Vec<usize> = headers.iter().map(|h| h.len().max(9)).collect();
    let mut line = String::from("RMS error  ");
    for (h, w) in headers.iter().zip(&widths) {
        line.push_str(&format!("  {h:>w$}"));
    }
    s.push_str(&line);
    s.push('\n');
    let mut line = String::from("           ");
    for (v, w) in run.errors.values().iter().zip(&widths) {
        line.push_str(&format!("  {:>w$}", format!("{v:.1e}")));
    }
    s.push_str(&line);
    s.push('\n');
    match &run.failure {
        Some(f) => s.push_str(&format!(
            "{f}; the errors are over the {:.3} s simulated\n",
            f.time() - run.times[0]
        )),
        None => s.push_str(&format!(
            "completed {:.3} s\n",
            run.times[run.times.len() - 1] - run.times[0]
        )),
    }
    s
}

/// The moved DOFs (all but the rollover's).
fn moved(model: &Model) -> Vec<usize> {
    (0..model.dofs.len())
        .filter(|&d| model.dofs[d].owner != DofOwner::Rollover)
        .collect()
}

fn states(model: &Model, run: &TrackRun) -> Result<String, CliError> {
    let n = model.dofs.len();
    let dofs = moved(model);
    let labels = dofs.iter().map(|&d| model.dofs[d].name.clone()).collect();
    // The base's translations in OpenSim's frame, as `gaitgen id` and `--reference` read them.
    let frame = model_frame(model);
    let base = model.floating.as_ref().map(|b| b.first_dof);
    let value = |r: usize, d: usize| -> f64 {
        match base {
            Some(b) if (b..b + 3).contains(&d) => {
                let q = &run.q[r * n + b..r * n + b + 3];
                to_model(frame, Frame::OpenSim, [q[0], q[1], q[2]])[d - b]
            }
            _ => run.q[r * n + d],
        }
    };
    let columns = dofs
        .iter()
        .map(|&d| (0..run.times.len()).map(|r| value(r, d)).collect())
        .collect();
    let mut storage = Storage::new("Coordinates", labels, run.times.clone(), columns)
        .map_err(|e| message(format!("{STATES}: {e}")))?;
    storage.in_degrees = Some(false);
    storage.metadata.push((
        "generator".to_string(),
        format!("gaitgen track {}", env!("CARGO_PKG_VERSION")),
    ));
    storage
        .to_text()
        .map_err(|e| message(format!("{STATES}: {e}")))
}

/// `time`, then per DOF its coordinate, the reference's, the controller's generalised force
/// and the reference's inverse dynamics; with the joints actuated (`external`), also the
/// external loads' generalised force (`ext.NAME`: the reactions', at the feet or on the base,
/// and the perturbation's); on the DOFs a device acts across (`device`), its generalised
/// force (`device.NAME`); then per spring of a device its misalignment (m) and force (N)
/// (`spring.NAME.misalignment`, `spring.NAME.force`; `interaction` a row of `[|d|, |F|]` per
/// spring per sample).
fn tracking_csv(
    model: &Model,
    run: &TrackRun,
    external: bool,
    device: &[usize],
    springs: &[crate::device::PointSpring],
    interaction: &[[f64; 2]],
) -> String {
    let n = model.dofs.len();
    let dofs = moved(model);
    let mut s = String::from("time");
    for &d in &dofs {
        let name = &model.dofs[d].name;
        s.push_str(&format!(
            ",{name},{name}.reference,tau.{name},tau.{name}.reference"
        ));
        if external {
            s.push_str(&format!(",ext.{name}"));
        }
        if device.contains(&d) {
            s.push_str(&format!(",device.{name}"));
        }
    }
    for spring in springs {
        let name = &spring.name;
        s.push_str(&format!(",spring.{name}.misalignment,spring.{name}.force"));
    }
    s.push('\n');
    for (r, t) in run.times.iter().enumerate() {
        s.push_str(&format!("{t}"));
        for &d in &dofs {
            let k = r * n + d;
            s.push_str(&format!(
                ",{},{},{},{}",
                run.q[k], run.q_ref[k], run.tau[k], run.tau_ref[k]
            ));
            if external {
                s.push_str(&format!(",{}", run.external[k]));
            }
            if device.contains(&d) {
                s.push_str(&format!(",{}", run.device[k]));
            }
        }
        let m = springs.len();
        for x in interaction.get(r * m..(r + 1) * m).unwrap_or(&[]) {
            s.push_str(&format!(",{},{}", x[0], x[1]));
        }
        s.push('\n');
    }
    s
}

/// Whether DOF `k` of a general joint is sagittal: its own step (the DOF itself, not a
/// function of it) rotates about the ground's lateral axis, or (the root's joint to the
/// ground) translates along its forward or vertical axis.
fn sagittal_general(model: &Model, joint: &GeneralJoint, k: usize, ground: bool) -> bool {
    let ax = model.ground_frame.axes();
    let along =
        |axis: &[f64; 3], i: usize| (0..3).all(|c| axis[c] == if c == i { 1.0 } else { 0.0 });
    joint.steps.iter().any(|step| match &step.amount {
        Amount::Dof {
            dof,
            function: Function::Identity,
        } if *dof == k => match step.kind {
            StepKind::Rotation => along(&step.axis, ax[0]),
            StepKind::Translation => {
                ground && (along(&step.axis, ax[1]) || along(&step.axis, ax[2]))
            }
        },
        _ => false,
    })
}

/// The sagittal DOFs (the base's forward and vertical translations and every X rotation; a
/// general joint's, [`sagittal_general`]), or
/// their generalised forces, simulated against the reference.
fn plot(model: &Model, run: &TrackRun, torques: bool) -> Result<String, CliError> {
    let n = model.dofs.len();
    let chosen: Vec<usize> = moved(model)
        .into_iter()
        .filter(|&d| match model.dofs[d].owner {
            DofOwner::Floating { index } => index == 1 || index == 2 || index == 3,
            DofOwner::Joint { axis, segment } => match model.segments[segment].joint.as_ref() {
                Some(j) => match j.kind {
                    JointKind::Rotation(axes) => axes.axes().get(axis) == Some(&Axis::X),
                    JointKind::General { index, .. } => sagittal_general(
                        model,
                        &model.general_joints[index],
                        axis,
                        model.segments[segment].parent.is_none(),
                    ),
                },
                None => false,
            },
            DofOwner::Rollover => false,
        })
        .collect();
    let column = |values: &[f64], d: usize| -> Vec<f64> {
        (0..run.times.len()).map(|r| values[r * n + d]).collect()
    };
    // The generalised forces applied: the controller's, the external loads' and a device's.
    let applied: Vec<f64> = (0..run.tau.len())
        .map(|k| run.tau[k] + run.external[k] + run.device[k])
        .collect();
    let (sim, reference) = if torques {
        (&applied, &run.tau_ref)
    } else {
        (&run.q, &run.q_ref)
    };
    let data: Vec<(String, Vec<f64>, Vec<f64>)> = chosen
        .iter()
        .map(|&d| {
            (
                model.dofs[d].name.clone(),
                column(sim, d),
                column(reference, d),
            )
        })
        .collect();
    let unit = if torques {
        "generalised force (N, Nm)"
    } else {
        "coordinate (m, rad)"
    };
    let charts: Vec<Chart<'_>> = data
        .iter()
        .map(|(name, s, r)| Chart {
            title: name,
            x_label: "time (s)",
            y_label: unit,
            x: &run.times,
            series: vec![
                Series {
                    label: "simulated",
                    y: s,
                },
                Series {
                    label: "reference",
                    y: r,
                },
            ],
            markers: vec![],
            bands: vec![],
        })
        .collect();
    stacked_svg(&charts, 720, 200).map_err(|e| message(format!("the plot: {e}")))
}

/// Per device DOF over the run's samples: the RMS of the device's generalised force, of the
/// controller's, of the reference's (its inverse dynamics less the external loads' generalised
/// forces: with the reactions at the feet, the joint torques of the inverse dynamics under
/// them), of their error (controller + device - reference), and the device's share of the
/// total (controller + device), `sum(device total) / sum(total^2)` (the shares of device and
/// controller add up to 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeviceShare {
    pub dof: usize,
    pub device: f64,
    pub controller: f64,
    pub reference: f64,
    pub error: f64,
    pub share: f64,
}

/// [`DeviceShare`] of each of `dofs`.
pub fn device_shares(model: &Model, run: &TrackRun, dofs: &[usize]) -> Vec<DeviceShare> {
    let n = model.dofs.len();
    let rows = run.times.len();
    let rms = |f: &dyn Fn(usize) -> f64| -> f64 {
        if rows == 0 {
            return 0.0;
        }
        ((0..rows).map(|r| f(r).powi(2)).sum::<f64>() / rows as f64).sqrt()
    };
    dofs.iter()
        .map(|&d| {
            let at = |r: usize| r * n + d;
            let controller = |r: usize| run.tau[at(r)];
            let total = |r: usize| controller(r) + run.device[at(r)];
            let reference = |r: usize| run.tau_ref[at(r)] - run.external[at(r)];
            let (dot, norm) = (0..rows).fold((0.0, 0.0), |(a, b), r| {
                (a + run.device[at(r)] * total(r), b + total(r) * total(r))
            });
            DeviceShare {
                dof: d,
                device: rms(&|r| run.device[at(r)]),
                controller: rms(&controller),
                reference: rms(&reference),
                error: rms(&|r| total(r) - reference(r)),
                share: if norm > 0.0 { dot / norm } else { 0.0 },
            }
        })
        .collect()
}

/// The device's table in the summary.
fn device_summary(model: &Model, run: &TrackRun, dofs: &[usize]) -> String {
    let shares = device_shares(model, run, dofs);
    let width = dofs
        .iter()
        .map(|&d| model.dofs[d].name.len())
        .max()
        .unwrap_or(0)
        .max(3);
    let headers = [
        "device",
        "controller",
        "reference",
        "controller+device-reference",
        "device share",
    ];
    let mut s = String::from(
        "device torques per DOF, RMS over the run (N m; N on a translational DOF); the share is \
         the device's projection on the total\n",
    );
    s.push_str(&format!("  {:<width$}", "DOF"));
    for h in headers {
        s.push_str(&format!("  {h:>w$}", w = h.len().max(9)));
    }
    s.push('\n');
    for x in &shares {
        s.push_str(&format!("  {:<width$}", model.dofs[x.dof].name));
        let values = [
            format!("{:.2e}", x.device),
            format!("{:.2e}", x.controller),
            format!("{:.2e}", x.reference),
            format!("{:.1e}", x.error),
            format!("{:.1} %", 100.0 * x.share),
        ];
        for (v, h) in values.iter().zip(headers) {
            s.push_str(&format!("  {v:>w$}", w = h.len().max(9)));
        }
        s.push('\n');
    }
    s
}

/// The springs' table in the summary: per spring the RMS and the largest misalignment and
/// force over the run.
fn interaction_summary(springs: &[crate::device::PointSpring], interaction: &[[f64; 2]]) -> String {
    let m = springs.len();
    let rows = interaction.len().checked_div(m).unwrap_or(0);
    let width = springs
        .iter()
        .map(|s| s.name.len())
        .max()
        .unwrap_or(0)
        .max(6);
    let mut s = format!(
        "limb/device interaction per spring over the run (seed 001's Fig. 21)\n  {:<width$}  \
         {:>18}  {:>18}  {:>14}  {:>14}\n",
        "spring", "misalignment RMS", "misalignment max", "force RMS", "force max"
    );
    for (i, spring) in springs.iter().enumerate() {
        let column = |c: usize| (0..rows).map(move |r| interaction[r * m + i][c]);
        let rms = |c: usize| {
            if rows == 0 {
                0.0
            } else {
                (column(c).map(|x| x * x).sum::<f64>() / rows as f64).sqrt()
            }
        };
        let max = |c: usize| column(c).fold(0.0f64, f64::max);
        s.push_str(&format!(
            "  {:<width$}  {:>15.2} mm  {:>15.2} mm  {:>12.2} N  {:>12.2} N\n",
            spring.name,
            1e3 * rms(0),
            1e3 * max(0),
            rms(1),
            max(1)
        ));
    }
    s
}

/// Seed 001's Fig. 21: the springs' misalignments and forces over the run.
fn interaction_plot(
    run: &TrackRun,
    springs: &[crate::device::PointSpring],
    interaction: &[[f64; 2]],
) -> Result<String, CliError> {
    let m = springs.len();
    let rows = run
        .times
        .len()
        .min(interaction.len().checked_div(m).unwrap_or(0));
    let columns: Vec<[Vec<f64>; 2]> = (0..m)
        .map(|i| {
            [0, 1].map(|c| {
                (0..rows)
                    .map(|r| interaction[r * m + i][c] * if c == 0 { 1e3 } else { 1.0 })
                    .collect()
            })
        })
        .collect();
    let charts: Vec<Chart<'_>> = [("misalignment", "mm"), ("interaction force", "N")]
        .iter()
        .enumerate()
        .map(|(c, (title, unit))| Chart {
            title,
            x_label: "time (s)",
            y_label: unit,
            x: &run.times[..rows],
            series: springs
                .iter()
                .zip(&columns)
                .map(|(s, col)| Series {
                    label: &s.name,
                    y: &col[c],
                })
                .collect(),
            markers: vec![],
            bands: vec![],
        })
        .collect();
    stacked_svg(&charts, 720, 240).map_err(|e| message(format!("the interaction plot: {e}")))
}

/// Seed 001's Fig. 15 (and 18): per device DOF, the device's generalised force, the
/// controller's, their sum and the reference's (as [`device_shares`] takes it).
fn device_plot(model: &Model, run: &TrackRun, dofs: &[usize]) -> Result<String, CliError> {
    let n = model.dofs.len();
    let column = |f: &dyn Fn(usize) -> f64| -> Vec<f64> { (0..run.times.len()).map(f).collect() };
    let data: Vec<(String, [Vec<f64>; 4])> = dofs
        .iter()
        .map(|&d| {
            let at = |r: usize| r * n + d;
            (
                model.dofs[d].name.clone(),
                [
                    column(&|r| run.device[at(r)]),
                    column(&|r| run.tau[at(r)]),
                    column(&|r| run.tau[at(r)] + run.device[at(r)]),
                    column(&|r| run.tau_ref[at(r)] - run.external[at(r)]),
                ],
            )
        })
        .collect();
    let unit = |d: usize| {
        if model.is_translational(d) {
            "generalised force (N)"
        } else {
            "torque (N m)"
        }
    };
    let charts: Vec<Chart<'_>> = data
        .iter()
        .zip(dofs)
        .map(
            |((name, [device, controller, total, reference]), &d)| Chart {
                title: name,
                x_label: "time (s)",
                y_label: unit(d),
                x: &run.times,
                series: vec![
                    Series {
                        label: "device",
                        y: device,
                    },
                    Series {
                        label: "controller",
                        y: controller,
                    },
                    Series {
                        label: "total (device + controller)",
                        y: total,
                    },
                    Series {
                        label: "inverse dynamics (reference)",
                        y: reference,
                    },
                ],
                markers: vec![],
                bands: vec![],
            },
        )
        .collect();
    stacked_svg(&charts, 720, 220).map_err(|e| message(format!("the device's plot: {e}")))
}
