// A regular wave: surface elevation and linear finite-depth (Airy) orbital kinematics with
// Wheeler stretching and the overflow-free depth ratios, the GPU twin of the evaluation in
// icedem/src/physics/wave.rs (SPEC §1.1, §2.3), the same names, in f32. The dispersion
// relation ω² = g·k·tanh(k·d)·(1 + (k·H/2)²) (SPEC §1.1) is solved on the host
// (WaveKinematics::try_new); the kernels read its result. A parity test
// (tests/parity_water.rs) holds the two together.
//
// Time: the host folds the time t0 of the step into the phase, φ0 = (φ − ω·t0) mod 2π in f64
// (wave.rs, GpuWaveKinematics::at), and every `t` [s] below is the time since t0 (0 within a
// step), so ω·t never grows large in f32. Position: x, y [m] reach the wave as absolute f32
// (water.wgsl, water_position), 6·10⁻⁵ m apart at 1 km; x, y, d̂·x and k·(d̂·x) each round
// by half an ulp, so θ is off by up to about k·(|x| + |y|)·2⁻²³ rad and η by a times that.
// The wave is seen shifted by ~10⁻⁴ m: measured at 1 km, η is off by 6·10⁻⁶ m for a 1 m
// high, 50 m long wave and by 8·10⁻⁵ m for a steep 1.5 m high, 12 m long one, under 10⁻³ of
// the buoyancy of a 0.125 m prism (tests/parity_water.rs). θ is then reduced to [−π, π]
// (Cody–Waite), where WGSL bounds the error of sin and cos (2⁻¹¹ absolute; none outside).

// The wave (WaveKinematics; wave.rs GpuWaveKinematics): amplitude a [m], wave number
// k [1/m], angular frequency ω [rad/s], depth d [m], horizontal direction d̂ [-], phase φ0
// [rad] at x = 0, t = t0.
struct WaveKinematics {
    amplitude: f32,
    k: f32,
    omega: f32,
    depth: f32,
    direction: vec2<f32>,
    phase: f32,
    pad: f32,
}

// 2π [rad] and its Cody–Waite split 2π = WAVE_TAU_HI + WAVE_TAU_LO: WAVE_TAU_HI = 201/32 has
// 8 significant bits, so n·WAVE_TAU_HI is exact for |n| < 2¹⁶ and θ − n·WAVE_TAU_HI is exact
// (Sterbenz), leaving one rounding in the small n·WAVE_TAU_LO.
const WAVE_TAU: f32 = 6.283185307179586;
const WAVE_TAU_HI: f32 = 6.28125;
const WAVE_TAU_LO: f32 = 0.0019353071795864769;

// e^x − 1 [-] without the cancellation of exp(x) − 1 near 0 (Rust's exp_m1; WGSL has none):
// the Taylor series to x⁸/8! for |x| < 0.5 (truncation below 1.4·10⁻⁸ relative), exp(x) − 1
// beyond, where the subtraction loses at most a factor 1.6 of exp's relative error.
fn exp_m1(x: f32) -> f32 {
    if abs(x) < 0.5 {
        return x * (1.0 + x / 2.0 * (1.0 + x / 3.0 * (1.0 + x / 4.0 * (1.0 + x / 5.0 * (1.0 + x / 6.0 * (1.0 + x / 7.0 * (1.0 + x / 8.0)))))));
    }
    return exp(x) - 1.0;
}

// Phase θ = k·(d̂·x) − ω·t + φ [rad] at horizontal position (x, y) [m] and time t [s] after
// t0, reduced to [−π, π].
fn wave_theta(wave: WaveKinematics, x: f32, y: f32, t: f32) -> f32 {
    let along = wave.direction.x * x + wave.direction.y * y;
    let theta = wave.k * along - wave.omega * t + wave.phase;
    let n = round(theta / WAVE_TAU);
    return (theta - n * WAVE_TAU_HI) - n * WAVE_TAU_LO;
}

// Surface elevation η [m] above still water at (x, y) [m] and time t [s] after t0
// (elevation): η = a·cos θ.
fn wave_elevation(wave: WaveKinematics, x: f32, y: f32, t: f32) -> f32 {
    return wave.amplitude * cos(wave_theta(wave, x, y, t));
}

// Wheeler-stretched height z′ ∈ [−d, 0] [m] of height z [m] under surface η [m], and
// dz′/dη [-] (stretched): (z′, dz′/dη); zero slope outside the water column.
fn wave_stretched(wave: WaveKinematics, z: f32, eta: f32) -> vec2<f32> {
    let d = wave.depth;
    if z >= eta {
        return vec2<f32>(0.0, 0.0);
    }
    if z <= -d {
        return vec2<f32>(-d, 0.0);
    }
    let column = d + eta;
    // Wheeler: z′ = d·(z − η)/(d + η)
    let zs = clamp(d * (z - eta) / column, -d, 0.0);
    return vec2<f32>(zs, -d * (d + z) / (column * column));
}

// Depth ratios (cosh(k(z′+d))/sinh(kd), sinh(k(z′+d))/sinh(kd)) [-] at stretched height
// `zs_in` [m], overflow-free (depth_ratios; `zs_in` is the Rust `zs` before its clamp).
fn wave_depth_ratios(wave: WaveKinematics, zs_in: f32) -> vec2<f32> {
    let k = wave.k;
    let zs = clamp(zs_in, -wave.depth, 0.0);
    let s = zs + wave.depth;
    // cosh(ks)/sinh(kd) = e^{k(s−d)}·(1 + e^{−2ks})/(1 − e^{−2kd}), all exponents ≤ 0;
    // s − d = z′.
    let decay = exp(k * zs);
    let denominator = -exp_m1(-2.0 * k * wave.depth);
    let cosh_ratio = decay * (1.0 + exp(-2.0 * k * s)) / denominator;
    let sinh_ratio = decay * -exp_m1(-2.0 * k * s) / denominator;
    return vec2<f32>(cosh_ratio, sinh_ratio);
}

// Orbital velocity u [m/s] at point p [m] and time t [s] after t0 (velocity), SPEC §2.3 with
// the §1.1 wave: u_h = a·ω·cosh(k(z′+d))/sinh(kd)·cos θ along d̂,
// w = a·ω·sinh(k(z′+d))/sinh(kd)·sin θ; the surface value above η, the seabed value below −d.
fn wave_velocity(wave: WaveKinematics, p: vec3<f32>, t: f32) -> vec3<f32> {
    let theta = wave_theta(wave, p.x, p.y, t);
    let sin_theta = sin(theta);
    let cos_theta = cos(theta);
    let zs = wave_stretched(wave, p.z, wave.amplitude * cos_theta).x;
    let ratios = wave_depth_ratios(wave, zs);
    let ch = ratios.x;
    let sh = ratios.y;
    let scale = wave.amplitude * wave.omega;
    return vec3<f32>(wave.direction * (scale * ch * cos_theta), scale * sh * sin_theta);
}

// Local acceleration ∂u/∂t [m/s²] at the fixed point p [m] and time t [s] after t0
// (acceleration), including the motion of the stretched height z′; no convective term.
fn wave_acceleration(wave: WaveKinematics, p: vec3<f32>, t: f32) -> vec3<f32> {
    let theta = wave_theta(wave, p.x, p.y, t);
    let sin_theta = sin(theta);
    let cos_theta = cos(theta);
    let stretch = wave_stretched(wave, p.z, wave.amplitude * cos_theta);
    let zs = stretch.x;
    let dzs_deta = stretch.y;
    let ratios = wave_depth_ratios(wave, zs);
    let ch = ratios.x;
    let sh = ratios.y;
    let omega = wave.omega;
    let scale = wave.amplitude * omega;
    // ∂η/∂t = a·ω·sin θ, so ∂z′/∂t = dz′/dη · a·ω·sin θ.
    let dzs_dt = dzs_deta * scale * sin_theta;
    let k = wave.k;
    let du = scale * (omega * ch * sin_theta + k * sh * dzs_dt * cos_theta);
    let dw = scale * (-omega * sh * cos_theta + k * ch * dzs_dt * sin_theta);
    return vec3<f32>(wave.direction * du, dw);
}
