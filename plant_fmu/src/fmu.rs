//! The plant as an FMI 2.0 co-simulation model: its variable table and the glue between the
//! layer's values and [`Plant`]. No physics here.
//!
//! Outputs are computed at the end of each `fmi2DoStep` (and at initialization) from the state
//! and the inputs held over that step; setting an input does not change an output at the same
//! communication point, so no output has direct feedthrough (the model structure's empty
//! dependency lists say so).

use crate::physics::{Plant, PlantInputs, PlantOutputs, PlantParams};
use fmi2::persist::{Persist, StateError, StateReader, StateWriter};
use fmi2::variables::{BaseType, Kind, Values, Variable};
use fmi2::{Block, Context, DefaultExperiment, Model, ModelInfo};
use std::sync::OnceLock;

const IN: Kind = Kind::Input;

fmi2::block! {
    /// The plant's inputs as FMU variables (held over each communication step).
    struct InputVars {
        u1: f64 = 46 => Variable::real(IN, 0.0, "N", "Total thrust, along the body z axis."),
        u2: f64 = 47 => Variable::real(IN, 0.0, "N", "Roll input; enters as (l/Ix)*u2 (eq. 1; a force, erratum 12)."),
        u3: f64 = 48 => Variable::real(IN, 0.0, "N", "Pitch input; enters as (l/Iy)*u3 (eq. 1; a force)."),
        u4: f64 = 49 => Variable::real(IN, 0.0, "N.m", "Yaw torque; enters as u4/Iz (eq. 1)."),
        d_ext_x: f64 = 50 => Variable::real(IN, 0.0, "m/s2", "Extra disturbance acceleration x, for any signal an importer injects."),
        d_ext_y: f64 = 51 => Variable::real(IN, 0.0, "m/s2", "Extra disturbance acceleration y."),
        d_ext_z: f64 = 52 => Variable::real(IN, 0.0, "m/s2", "Extra disturbance acceleration z."),
    }
}

impl From<&InputVars> for PlantInputs {
    fn from(i: &InputVars) -> Self {
        PlantInputs {
            u: [i.u1, i.u2, i.u3, i.u4],
            d_ext: [i.d_ext_x, i.d_ext_y, i.d_ext_z],
        }
    }
}

/// The parameters as the importer set them.
pub fn params_from(v: &Values) -> Result<PlantParams, String> {
    PlantParams::read(v)
}

fn inputs_from(v: &Values) -> Result<PlantInputs, String> {
    InputVars::read(v).map(|i| PlantInputs::from(&i))
}

fn write_outputs(o: &PlantOutputs, v: &mut Values) {
    o.write(v);
}

/// The outputs written at time `t` (s), refused if one is not finite. The state's own check
/// ([`Plant::step`]) catches a diverging integration; an output can still overflow from a
/// parameter far beyond any physical range (an initial speed of 1e308 m/s through the wind's
/// drag, say), and an importer must never read inf or NaN with `fmi2OK`.
fn check_outputs(v: &Values, t: f64) -> Result<(), String> {
    static OUTPUTS: OnceLock<Vec<(usize, &'static str)>> = OnceLock::new();
    let outputs = OUTPUTS.get_or_init(|| {
        info()
            .variables
            .iter()
            .filter(|var| var.kind.is_output() && var.base_type() == BaseType::Real)
            .map(|var| (var.vr as usize, var.name))
            .collect()
    });
    if outputs.iter().all(|&(vr, _)| v.real[vr].is_finite()) {
        return Ok(());
    }
    let bad: Vec<String> = outputs
        .iter()
        .filter(|&&(vr, _)| !v.real[vr].is_finite())
        .map(|&(vr, name)| format!("{name} = {}", v.real[vr]))
        .collect();
    Err(format!(
        "At t = {t} s the plant's outputs are not finite ({}): a parameter lies far outside the range the model is valid for (the initial state, gravity, the cable, the wind or the sensor noise).",
        bad.join(", ")
    ))
}

/// The model's facts and its variable table: the parameters, inputs and outputs blocks.
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| {
        static TABLE: fmi2::model::TableCell = fmi2::model::TableCell::new();
        let (variables, enum_types) = TABLE.init(|| {
            let mut vars = PlantParams::variables();
            InputVars::declare(&mut vars);
            PlantOutputs::declare(&mut vars);
            vars
        });
        ModelInfo {
            model_name: "QuadrotorPlant",
            model_identifier: "QuadrotorPlant",
            description: "Quadrotor dynamics of eq. (1) of 'ESO based adaptive neural network control for a quadrotor against wind and payload disturbances', with the paper's wind and payload disturbances, a cable-suspended payload, Dryden wind with drag, rotor lag and saturation, and sensor noise.",
            version: env!("CARGO_PKG_VERSION"),
            variables,
            enum_types,
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 10.0,
                step_size: 1e-3,
            },
            documentation: "<p>World frame, z up, SI units. With every model parameter at its default the plant is exactly eq. (1) with Table 1's values (gravity outside the 1/m bracket, erratum 1), undisturbed. Fixed-step RK4 on the absolute grid start + k*solver_step; random signals are counter-based functions of (seed, grid index), so results do not depend on how an importer splits time.</p><p>Outputs are computed at the end of each step from the state and the inputs held over that step: no output depends directly on an input at the same communication point.</p>",
        }
    })
}

/// The plant FMU's model: the physics once initialized.
#[derive(Clone, Debug, Default)]
pub struct PlantModel {
    plant: Option<Plant>,
}

impl Persist for PlantModel {
    fn save(&self, w: &mut StateWriter) {
        match &self.plant {
            Some(p) => {
                w.bool(true);
                p.save(w);
            }
            None => w.bool(false),
        }
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        if r.bool()? {
            let mut p = Plant::new(PlantParams::default(), 0.0).map_err(StateError)?;
            p.load(r)?;
            self.plant = Some(p);
        } else {
            self.plant = None;
        }
        Ok(())
    }
}

impl Model for PlantModel {
    fn info() -> &'static ModelInfo {
        info()
    }

    fn new() -> Self {
        PlantModel::default()
    }

    fn init_outputs(&mut self, values: &mut Values, start_time: f64) {
        if let Ok(p) = params_from(values).and_then(|p| Plant::new(p, start_time)) {
            write_outputs(&p.outputs(), values);
        }
    }

    fn initialize(
        &mut self,
        values: &mut Values,
        start_time: f64,
        ctx: &Context<'_>,
    ) -> Result<(), String> {
        let params = params_from(values)?;
        let plant = Plant::new(params, start_time)?;
        let p = plant.params();
        ctx.notice(&format!(
            "QuadrotorPlant initialized at t = {start_time} s: payload_model = {}, wind_model = {}, rotor_model = {}, frame = {}, measurement_noise = {}, solver_step = {} s.",
            p.payload_model.name(),
            p.wind_model.name(),
            p.rotor_model.name(),
            p.frame.name(),
            p.measurement_noise,
            p.solver_step
        ));
        let eta = p.rotor_efficiencies();
        if p.fault_rotor != 0 || eta.iter().any(|&e| e != 1.0) {
            let fault = if p.fault_rotor == 0 {
                "no fault".to_string()
            } else {
                format!(
                    "rotor {} efficiency x {} from t = {} s",
                    p.fault_rotor, p.fault_efficiency, p.fault_onset
                )
            };
            let effect = if p.rotor_model == crate::physics::RotorModel::FirstOrder {
                ""
            } else {
                " (ignored: they act only with rotor_model = first_order)"
            };
            ctx.notice(&format!(
                "QuadrotorPlant rotor efficiencies {eta:?}, {fault}{effect}."
            ));
        }
        write_outputs(&plant.outputs(), values);
        check_outputs(values, start_time)?;
        self.plant = Some(plant);
        Ok(())
    }

    fn do_step(
        &mut self,
        values: &mut Values,
        t: f64,
        h: f64,
        _ctx: &Context<'_>,
    ) -> Result<(), String> {
        let plant = self
            .plant
            .as_mut()
            .ok_or("the plant was not initialized (internal error).")?;
        plant.step(&inputs_from(values)?, h)?;
        write_outputs(&plant.outputs(), values);
        check_outputs(values, t + h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_values_are_the_physics_defaults() {
        let v = Values::from_start(info().variables);
        assert_eq!(params_from(&v).unwrap(), PlantParams::default());
    }

    #[test]
    fn an_overflowing_output_is_refused_with_its_name() {
        // vz0 = f64::MAX through the Dryden wind's drag: the state is finite, the disturbance
        // output is not.
        let mut v = Values::from_start(info().variables);
        let var = |name: &str| info().variables.iter().find(|x| x.name == name).unwrap();
        v.real[var("vz0").vr as usize] = f64::MAX;
        let dryden = crate::physics::WindModel::Dryden as i32;
        v.integer[var("wind_model").vr as usize] = dryden;
        let plant = Plant::new(params_from(&v).unwrap(), 0.0).unwrap();
        write_outputs(&plant.outputs(), &mut v);
        let e = check_outputs(&v, 0.0).unwrap_err();
        assert!(
            e.starts_with("At t = 0 s the plant's outputs are not finite (")
                && e.contains(" = inf"),
            "{e}"
        );
        // At the start values every output is finite.
        let mut ok = Values::from_start(info().variables);
        let plant = Plant::new(params_from(&ok).unwrap(), 0.0).unwrap();
        write_outputs(&plant.outputs(), &mut ok);
        assert_eq!(check_outputs(&ok, 0.0), Ok(()));
    }

    #[test]
    fn every_output_is_declared() {
        for name in PlantOutputs::NAMES {
            assert!(
                info()
                    .variables
                    .iter()
                    .any(|v| v.name == name && v.kind.is_output()),
                "output {name} has no variable"
            );
        }
    }
}
