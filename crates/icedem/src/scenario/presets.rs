//! Scenarios built in code (not from TOML) for virtual tests, validation cases and the engine
//! tests: small level sheets with the template's ice and element parameters.

use glam::DVec3;

use super::model::*;
use super::validate::{
    DEFAULT_BOND_FRICTION_ANGLE_DEG, DEFAULT_COMPRESSIVE_TO_TENSILE, DEFAULT_CRUSHING,
    DEFAULT_CRUSHING_REMOVAL_FRACTION,
};

/// A small level sheet drifting at `speed` [m/s] towards an upward 60° cone at the origin.
pub fn sheet_against_cone(length: f64, width: f64, thickness: f64, d: f64, speed: f64) -> Scenario {
    Scenario {
        title: "test".into(),
        ice: Ice {
            density: 900.0,
            temperature_c: Some(-10.0),
            salinity_ppt: Some(5.0),
            brine_volume: 0.0272,
            beta: 0.493,
            flexural_strength: 0.667e6,
            compressive_strength: 2.0e6,
            strain_rate: 1e-3,
            source: StrengthSource::PhysicalProperties,
            level: Some(LevelIce {
                length,
                width,
                thickness,
                particle_diameter: d,
                packing: Packing::Cubic,
                position: [-1.0 - length, -0.5 * width],
                velocity: DVec3::new(speed, 0.0, 0.0),
                kb_kn: 1.0,
                ramp_time: 0.0,
            }),
            floes: None,
            ridge: None,
            brash: None,
        },
        water: Water {
            density: 1025.0,
            gravity: 9.80665,
            current: DVec3::ZERO,
            wave: None,
        },
        structure: Structure {
            position: DVec3::new(0.0, 0.0, -1.5),
            shape: Shape::Cone {
                direction: ConeDirection::Upward,
                waterline_diameter: 1.2,
                angle: 60f64.to_radians(),
                cone_height: 1.2,
                shaft_diameter: 0.5,
                shaft_height: 0.5,
            },
            segments: 32,
            friction: 0.15,
            legs: vec![DVec3::ZERO],
            dynamics: Dynamics::Fixed,
            panels: None,
        },
        element: Element {
            youngs_modulus: 1e9,
            stiffness_ratio: 0.5,
            friction: 0.3,
            structure_friction: 0.15,
            rolling_friction: 0.0,
            restitution: 0.3,
            structure_restitution: 0.3,
            drag_coefficient: 1.0,
            added_mass_coefficient: 0.5,
            rotational_drag_coefficient: 0.5,
            bond_tensile_strength_max: 1.2e6,
            bond_shear_strength_max: 2.4e6,
            bond_tensile_strength: 0.493 * 1.2e6,
            bond_shear_strength: 0.493 * 2.4e6,
            bond_radius_multiplier: 1.0,
            bond_damping_ratio: 0.36,
            failure: FailureModel::MohrCoulomb,
            bond_friction_angle: DEFAULT_BOND_FRICTION_ANGLE_DEG.to_radians(),
            bond_compressive_strength_max: DEFAULT_COMPRESSIVE_TO_TENSILE * 1.2e6,
            bond_compressive_strength: 0.493 * DEFAULT_COMPRESSIVE_TO_TENSILE * 1.2e6,
            crushing: DEFAULT_CRUSHING.then_some(Crushing {
                pressure: None,
                pressure_area_exponent: 0.0,
                removal_fraction: DEFAULT_CRUSHING_REMOVAL_FRACTION,
            }),
        },
        run: Run {
            duration: 1.0,
            time_step: None,
            time_step_divisor: 50.0,
            output_interval: 0.01,
            frame_interval: 0.1,
            checkpoint_interval: super::validate::DEFAULT_CHECKPOINT_INTERVAL,
            skin: 0.2,
            seed: 1,
        },
    }
}

/// The same sheet with the structure moved far away (free ice).
pub fn free_sheet(length: f64, width: f64, thickness: f64, d: f64) -> Scenario {
    let mut s = sheet_against_cone(length, width, thickness, d, 0.0);
    s.structure.position = DVec3::new(1000.0, 1000.0, -1.5);
    if let Some(level) = s.ice.level.as_mut() {
        level.kb_kn = 0.0;
    }
    s
}
