//! The stages' buffers and kernels as [`GpuEngine::with_capacities`] builds them, one function
//! (or small struct) per stage, in the order a step runs them: what each stage uploads and
//! binds is read in one place, and the engine's constructor only wires the parts together.
//!
//! [`GpuEngine::with_capacities`]: super::GpuEngine::with_capacities

use super::layouts::{
    AnchorGpu, BondClassGpu, BondsParams, BreakEntry, ContactLawGpu, IntegrateParams, MotionParams,
    MotionState,
};
use super::{
    towed_velocity, GpuEngineError, BATCH, BONDS_WGSL, CONTACTS_WGSL, INTEGRATE_WGSL, LOG_CAPACITY,
    MOTION_WGSL,
};
use crate::device::{Gpu, GpuError};
use crate::kernel::{self, Kernel};
use crate::physics::bond::{GpuBondConst, GpuBondLaw};
use crate::physics::crushing::GpuCrushingParams;
use crate::physics::water::GpuWaterLaw;
use crate::position;
use crate::stages::neighbors::Neighbors;
use crate::stages::structure::{
    near_structure_count, Entries, GpuMesh, GpuPose, GpuStructurePart, ParticleColumns,
    StructurePanels, StructureStage,
};
use crate::state::{DeviceState, BREAK_MODE_BITS};
use bytemuck::Zeroable;
use glam::DVec3;
use icedem::model::mesh_grid::MeshGrid;
use icedem::model::{Model, StructureMotion};
use icedem::physics::bond::BondConst;

/// A kernel and the bind group it runs with.
pub(super) type Bound = (Kernel, wgpu::BindGroup);

/// The model's features the GPU engine does not run, refused before anything is uploaded;
/// else the crushing law as the device holds it.
pub(super) fn refuse_unsupported(model: &Model) -> Result<GpuCrushingParams, GpuEngineError> {
    if model.steps >= 1 << (32 - BREAK_MODE_BITS) {
        return Err(GpuEngineError::TooManySteps(model.steps));
    }
    if model.part_names.len() > 1 {
        return Err(GpuEngineError::SeveralParts(model.part_names.clone()));
    }
    GpuCrushingParams::of(model.crushing.as_ref()).map_err(GpuEngineError::Crushing)
}

/// Stage `contacts`: the contact law's uniform (kept: an enlarged pair list binds it again)
/// and the kernel.
pub(super) struct ContactsSetup {
    pub law: wgpu::Buffer,
    pub kernel: Bound,
}

impl ContactsSetup {
    pub fn new(gpu: &Gpu, model: &Model, state: &DeviceState, nb: &Neighbors) -> ContactsSetup {
        let c = &model.contact;
        let law = kernel::uniform(
            gpu,
            "contact law",
            &ContactLawGpu {
                youngs_modulus: c.youngs_modulus as f32,
                stiffness_ratio: c.stiffness_ratio as f32,
                friction: c.friction as f32,
                zeta: icedem::physics::contact::damping_ratio(c.restitution) as f32,
                rubble_friction: c.rubble_friction as f32,
                rolling_friction: c.rolling_friction as f32,
                dt: model.dt as f32,
                l: state.l as f32,
                n: state.n,
                pad_a: 0,
                pad_b: 0,
                pad_c: 0,
            },
        );
        let k = Kernel::auto(gpu, "contacts", CONTACTS_WGSL, "compute_contacts");
        let g = super::contacts_group(gpu, &k, &law, state, nb);
        ContactsSetup {
            law,
            kernel: (k, g),
        }
    }
}

/// Stage `bonds`: the break log the kernel writes, its capacity, the uniforms and tables
/// only the kernel reads (`held`: kept alive, counted in the memory), and the kernel.
pub(super) struct BondsSetup {
    pub break_log: wgpu::Buffer,
    pub log_capacity: u32,
    pub held: [wgpu::Buffer; 3],
    pub kernel: Bound,
}

impl BondsSetup {
    pub fn new(
        gpu: &Gpu,
        model: &Model,
        state: &DeviceState,
        classes: &[(u8, BondConst)],
    ) -> Result<BondsSetup, GpuError> {
        let log_capacity = (model.bonds.len() as u32).clamp(1, LOG_CAPACITY);
        let break_log = kernel::zeroed::<BreakEntry>(gpu, "break log", log_capacity as usize)?;
        let params = kernel::uniform(
            gpu,
            "bonds params",
            &BondsParams {
                bonds: model.bonds.len() as u32,
                log_capacity,
                dt: model.dt as f32,
                l: state.l as f32,
            },
        );
        let class_buf: Vec<BondClassGpu> = classes
            .iter()
            .map(|(law, konst)| BondClassGpu {
                law: *law as u32,
                pad_a: 0,
                pad_b: 0,
                pad_c: 0,
                konst: GpuBondConst::from(konst),
            })
            .collect();
        let laws: Vec<GpuBondLaw> = model.bond_laws.iter().map(|l| l.into()).collect();
        let class_buf = kernel::storage(gpu, "bond classes", &class_buf)?;
        let laws = kernel::storage(gpu, "bond laws", &laws)?;
        let k = Kernel::auto(gpu, "bonds", BONDS_WGSL, "compute_bonds");
        let g = k.bind_at(
            gpu,
            &[
                (0, &params),
                (1, &state.cell),
                (2, &state.offset),
                (3, &state.velocity_half),
                (4, &state.omega_half),
                (5, &state.bond_pair),
                (6, &state.bond_class),
                (7, &class_buf),
                (8, &laws),
                (9, &state.bond_broken),
                (10, &state.bond_state),
                (11, &state.bond_load),
                (12, &state.status),
                (13, &break_log),
                (14, &state.info),
            ],
        );
        Ok(BondsSetup {
            break_log,
            log_capacity,
            held: [params, class_buf, laws],
            kernel: (k, g),
        })
    }
}

/// Stage `structure`: the mesh and its contact grid as the CPU engine builds them
/// (`Simulation::new`), the entry list (`entries` to start with, else twice the particles
/// near the structure, at least 1,024), the panels, and the crushing law where it is on.
pub(super) fn structure_stage(
    gpu: &Gpu,
    model: &Model,
    state: &DeviceState,
    r_max: f64,
    entries: Option<u32>,
    crushing: GpuCrushingParams,
) -> Result<StructureStage, GpuEngineError> {
    let l = state.l;
    let grid = MeshGrid::new(&model.mesh, 4.0 * r_max, r_max)
        .map_err(|e| GpuEngineError::Model(format!("structure grid: {e}")))?;
    let mesh = GpuMesh::new(gpu, &model.mesh, &grid, l)?;
    let entries = entries.unwrap_or_else(|| {
        let positions = model.particles.iter().map(|q| q.position);
        let near = near_structure_count(&grid, positions, model.skin);
        (2 * near as u32).max(1024)
    });
    let mut structure = StructureStage::new(
        gpu,
        mesh,
        ParticleColumns {
            cell: &state.cell,
            offset: &state.offset,
            velocity: &state.velocity,
            omega: &state.omega,
            status: &state.status,
        },
        state.n,
        &model.contact,
        (model.dt, l, model.skin),
        GpuPose::new(
            DVec3::ZERO,
            towed_velocity(&model.motion),
            model.structure_reference,
            l,
        ),
        Entries::Room(entries),
        model.panels.as_ref().map(|layout| StructurePanels {
            layout,
            leg_of_vertex: &model.leg_of_vertex,
        }),
    )?;
    if crushing.on != 0 {
        structure.set_crushing(gpu, crushing, &state.remaining)?;
    }
    Ok(structure)
}

/// Stage `motion` (the structure's answer to the ice load): its uniform (held), its state
/// (read back after each batch while it moves) and the one-thread kernel.
pub(super) struct MotionSetup {
    pub params: wgpu::Buffer,
    pub state: wgpu::Buffer,
    pub moving: bool,
    pub kernel: Bound,
}

impl MotionSetup {
    pub fn new(
        gpu: &Gpu,
        model: &Model,
        state: &DeviceState,
        structure: &StructureStage,
    ) -> Result<MotionSetup, GpuError> {
        let l = state.l;
        let (mode, towed, stiffness, damping, free, mass) = match &model.motion {
            StructureMotion::Fixed => (0, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, 1.0),
            StructureMotion::Springs(o) => (
                1,
                DVec3::ZERO,
                o.stiffness,
                o.damping,
                DVec3::from(o.free_directions().map(|f| if f { 1.0 } else { 0.0 })),
                o.mass,
            ),
            StructureMotion::Towed(v) => (2, *v, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, 1.0),
        };
        let f4 = |v: DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
        let (reference_cell, reference_offset) = position::split(model.structure_reference, l);
        let params = kernel::uniform(
            gpu,
            "motion params",
            &MotionParams {
                mode,
                pad: 0,
                dt: model.dt as f32,
                l: l as f32,
                towed: f4(towed, 0.0),
                stiffness: f4(stiffness, mass),
                damping: f4(damping, 0.0),
                free: f4(free, 0.0),
                reference_cell,
                reference_offset,
            },
        );
        let initial = MotionState {
            velocity: f4(towed, 0.0),
            ..MotionState::zeroed()
        };
        let motion_state = kernel::storage(gpu, "motion state", &[initial])?;
        let k = Kernel::auto(gpu, "motion", MOTION_WGSL, "move_structure");
        let g = k.bind_at(
            gpu,
            &[
                (0, &params),
                (1, &structure.total),
                (2, &structure.pose),
                (3, &motion_state),
                (4, &state.status),
            ],
        );
        Ok(MotionSetup {
            params,
            state: motion_state,
            moving: mode != 0,
            kernel: (k, g),
        })
    }
}

/// Stage `integrate` and the per-step bookkeeping kernels beside it (`end_step`,
/// `log_step`), with the buffers they share: the uniform (rewritten each submission), the
/// water law, the anchors and the structure's force log.
pub(super) struct IntegrateSetup {
    pub params: wgpu::Buffer,
    pub water_law: wgpu::Buffer,
    pub anchors: wgpu::Buffer,
    pub force_log: wgpu::Buffer,
    pub integrate: Bound,
    pub end_step: Bound,
    pub log_step: Bound,
}

impl IntegrateSetup {
    pub fn new(
        gpu: &Gpu,
        model: &Model,
        state: &DeviceState,
        nb: &Neighbors,
        structure: &StructureStage,
        crushing: GpuCrushingParams,
    ) -> Result<IntegrateSetup, GpuError> {
        let anchors = kernel::storage(gpu, "anchors", &anchor_rows(model, state.l))?;
        let force_log = kernel::zeroed::<GpuStructurePart>(gpu, "force log", BATCH as usize)?;
        let params = kernel::uniform(
            gpu,
            "integrate params",
            &IntegrateParams {
                n: state.n,
                base_step: 0,
                dt: model.dt as f32,
                l: state.l as f32,
                local_damping: 0.0,
                crushing: crushing.on,
                pad: [0.0; 2],
            },
        );
        let water_law = kernel::uniform(gpu, "water", &GpuWaterLaw::at(&model.water, 0.0));
        let source = INTEGRATE_WGSL;
        let k = Kernel::auto(gpu, "integrate", source, "integrate");
        let g = super::integrate_group(
            gpu,
            &k,
            [&params, &water_law, &anchors],
            structure,
            state,
            nb,
        );
        let integrate = (k, g);
        let k = Kernel::auto(gpu, "integrate", source, "end_step");
        let g = k.bind_at(gpu, &[(19, &state.status)]);
        let end_step = (k, g);
        let k = Kernel::auto(gpu, "integrate", source, "log_step");
        let g = k.bind_at(
            gpu,
            &[
                (0, &params),
                (19, &state.status),
                (20, &structure.total),
                (21, &force_log),
            ],
        );
        Ok(IntegrateSetup {
            params,
            water_law,
            anchors,
            force_log,
            integrate,
            end_step,
            log_step: (k, g),
        })
    }
}

/// The model's anchors as the device holds them: origin in cells of `l` [m] with the
/// stiffness in its w lane, velocity with the damping in w, and the ramp time.
fn anchor_rows(model: &Model, l: f64) -> Vec<AnchorGpu> {
    model
        .anchors
        .iter()
        .map(|a| {
            let (cell, mut offset) = position::split(a.origin, l);
            offset[3] = a.stiffness as f32;
            AnchorGpu {
                origin_cell: cell,
                origin_offset: offset,
                velocity: [
                    a.velocity.x as f32,
                    a.velocity.y as f32,
                    a.velocity.z as f32,
                    a.damping as f32,
                ],
                ramp: [a.ramp_time as f32, 0.0, 0.0, 0.0],
            }
        })
        .collect()
}
