// Gravity and water forces on one particle (SPEC §2.3): buoyancy of the submerged part (a
// vertical prism or the spherical cap), quadratic drag against current + orbital velocity,
// the wave's inertia force with added mass, and a small rotational drag. The GPU twin of
// icedem/src/physics/water.rs, the same names, in f32; it needs wave.wgsl before it. A parity
// test (tests/parity_water.rs) holds the two together.
//
// Where a particle is: the law reads an absolute f32 position, formed from position.wgsl's
// cell and offset by water_position (cell·L exact, one rounding in the sum). That is enough
// here, unlike for contacts: x and y only enter the wave phase, and their 6·10⁻⁵ m spacing at
// 1 km shows the wave shifted by ~10⁻⁴ m (wave.wgsl: an elevation error of 6·10⁻⁶ m for a
// 1 m high, 50 m long wave, 8·10⁻⁵ m for a steep 12 m one, under 10⁻³ of a 0.125 m prism's
// buoyancy). z is the height above still water, and floating ice stays within a few metres
// of z = 0, where f32 rounds by 2.4·10⁻⁷ m or less (at 4 m): a 10⁻⁵ m change of draft, 8·10⁻⁵
// of the buoyancy of a 0.125 m prism, is resolved. (Ice far below or above the surface would
// lose that, but there the submerged fraction is 0 or 1 and does not depend on z.)
//
// Time: `t` [s] is the time since the law's t0 (water.rs GpuWaterLaw::at), which the host
// folds into the wave's phase in f64; the ramp reads the absolute time t0 + t in f32 (a
// smooth factor, 1 once the wave has grown).

// A particle as the water sees it (Floater): centre [m] (still water at z = 0), sphere
// radius r [m], represented volume V [m³], prism height hp [m], mass m [kg].
struct Floater {
    position: vec3<f32>,
    radius: f32,
    volume: f32,
    height: f32,
    mass: f32,
}

// Gravity, water and wave on one particle (WaterLoad): force [N] (gravity + buoyancy + drag
// + inertia), torque [N·m] (rotational drag), added mass [kg].
struct WaterLoad {
    force: vec3<f32>,
    torque: vec3<f32>,
    added_mass: f32,
}

// How the submerged volume is computed (WaterLaw::buoyancy).
const BUOYANCY_PRISM: u32 = 0u;
const BUOYANCY_SPHERICAL_CAP: u32 = 1u;

const WATER_PI: f32 = 3.141592653589793;

// Water and gravity parameters (WaterLaw; water.rs GpuWaterLaw): current u [m/s] (xyz),
// density ρw [kg/m³], gravity g [m/s²], drag Cd [-], added mass Cm [-], rotational drag [-],
// buoyancy model (BUOYANCY_*), whether the wave acts (0 or 1), ramp duration T_ramp [s], the
// time t0 [s] the wave's phase is taken at, then the wave.
struct WaterLaw {
    current: vec4<f32>,
    density: f32,
    gravity: f32,
    drag_coefficient: f32,
    added_mass_coefficient: f32,
    rotational_drag_coefficient: f32,
    buoyancy: u32,
    has_wave: u32,
    wave_ramp: f32,
    time: f32,
    pad_a: f32,
    pad_b: f32,
    pad_c: f32,
    wave: WaveKinematics,
}

// The absolute position [m] of a particle in cells of size `l` [m] (position.wgsl), for the
// water law only (see the top of this file for why f32 suffices here).
fn water_position(cell: vec3<i32>, offset: vec3<f32>, l: f32) -> vec3<f32> {
    return vec3<f32>(cell) * l + offset;
}

// Smooth start-up factor of a wave [-] at time t [s] for a ramp of `duration` [s] (ramp):
// ½·(1 − cos(π·t/T_ramp)) for t < T_ramp, then 1.
fn ramp(t: f32, duration: f32) -> f32 {
    if t >= duration || duration <= 0.0 {
        return 1.0;
    }
    return 0.5 * (1.0 - cos(WATER_PI * t / duration));
}

// Submerged fraction [-] of a sphere of radius r [m] whose centre is at height z [m] above
// the water level (sphere_submerged_fraction): the cap π·s²(3r − s)/3 over 4πr³/3.
fn sphere_submerged_fraction(z: f32, r: f32) -> f32 {
    let s = clamp(r - z, 0.0, 2.0 * r);
    return s * s * (3.0 * r - s) / (4.0 * r * r * r);
}

// Submerged fraction [-] of a vertical prism of height h [m] centred at z [m]
// (prism_submerged_fraction).
fn prism_submerged_fraction(z: f32, h: f32) -> f32 {
    return clamp((0.5 * h - z) / h, 0.0, 1.0);
}

// Submerged fraction [-] of particle p under a water surface at height `level` [m]
// (WaterLaw::submerged_fraction).
fn water_submerged_fraction(law: WaterLaw, p: Floater, level: f32) -> f32 {
    let z = p.position.z - level;
    if law.buoyancy == BUOYANCY_SPHERICAL_CAP {
        return sphere_submerged_fraction(z, p.radius);
    }
    return prism_submerged_fraction(z, p.height);
}

// Gravity and water forces at time t [s] after the law's t0 on particle p moving at v [m/s]
// and spinning at w [rad/s] (WaterLaw::load). In a wave: hydrostatic buoyancy up to the local
// surface η (the vertical Froude–Krylov force of a long wave), drag on the velocity relative
// to current + orbital velocity, inertia ρw·V_sub·(a_h + Cm·a) with a the orbital
// acceleration and a_h its horizontal part.
fn water_load(law: WaterLaw, p: Floater, v: vec3<f32>, w: vec3<f32>, t: f32) -> WaterLoad {
    var level = 0.0;
    var u_wave = vec3<f32>(0.0);
    var a_wave = vec3<f32>(0.0);
    if law.has_wave != 0u {
        let x = p.position;
        let f = ramp(law.time + t, law.wave_ramp);
        level = f * wave_elevation(law.wave, x.x, x.y, t);
        u_wave = f * wave_velocity(law.wave, x, t);
        a_wave = f * wave_acceleration(law.wave, x, t);
    }
    let f = water_submerged_fraction(law, p, level);
    let v_sub = f * p.volume;
    let gravity = vec3<f32>(0.0, 0.0, -p.mass * law.gravity);
    let buoyancy = vec3<f32>(0.0, 0.0, law.density * law.gravity * v_sub);
    let a_h = vec3<f32>(a_wave.x, a_wave.y, 0.0);
    let inertia = law.density * v_sub * (a_h + law.added_mass_coefficient * a_wave);
    // Drag ½·ρw·Cd·A_sub·|u − v|·(u − v), A_sub = π·r²·(submerged fraction).
    let rel = law.current.xyz + u_wave - v;
    let area = WATER_PI * p.radius * p.radius * f;
    let drag = 0.5 * law.density * law.drag_coefficient * area * length(rel) * rel;
    // Rotational drag −c·ρw·r⁵·|ω|·ω·f.
    let r5 = p.radius * p.radius * p.radius * p.radius * p.radius;
    let torque = -law.rotational_drag_coefficient * law.density * r5 * f * length(w) * w;
    return WaterLoad(gravity + buoyancy + drag + inertia, torque, law.added_mass_coefficient * law.density * v_sub);
}
