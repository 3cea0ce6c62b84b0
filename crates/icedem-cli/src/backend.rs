//! `--backend cpu|gpu|auto`: which engine a command steps on.

use icedem::engine::backend;
use icedem::model::backend::{Backend, BackendMaker};
use icedem::model::Model;

/// The engine to step on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendArg {
    /// The CPU engine (f64, all cores).
    Cpu,
    /// The GPU engine (wgpu: Vulkan, Metal or DX12; f32 with cell + offset positions).
    Gpu,
    /// The GPU when a hardware one is usable for the model, else the CPU; says which.
    Auto,
}

impl BackendArg {
    /// The maker `icedem::run::RunOptions::backend` takes (`None`: the CPU).
    pub fn maker(self) -> Option<BackendMaker> {
        match self {
            BackendArg::Cpu => None,
            BackendArg::Gpu => Some(icedem_gpu::backend::make),
            BackendArg::Auto => Some(auto),
        }
    }

    /// The backend for `model` on `threads` threads.
    pub fn make(self, model: &Model, threads: usize) -> anyhow::Result<Box<dyn Backend>> {
        match self.maker() {
            None => Ok(backend::cpu(model, threads)?),
            Some(make) => make(model, threads).map_err(|e| anyhow::anyhow!(e)),
        }
    }
}

/// `auto`: a hardware GPU that can run the model, else the CPU; either way one line on stderr
/// says which and why.
fn auto(model: &Model, threads: usize) -> Result<Box<dyn Backend>, String> {
    let why_not = match icedem_gpu::Gpu::open() {
        Err(e) => e.to_string(),
        Ok(g) if g.is_software() => format!(
            "the only GPU adapter is a software one ({}), slower than the CPU engine",
            g.describe()
        ),
        Ok(_) => match icedem_gpu::backend::make(model, threads) {
            Ok(b) => {
                eprintln!("backend auto: {}", b.device());
                return Ok(b);
            }
            Err(e) => e,
        },
    };
    let b = backend::cpu(model, threads).map_err(|e| e.to_string())?;
    eprintln!("backend auto: {} ({why_not})", b.device());
    Ok(b)
}
